//! The CAREX and DAREX benchmark collections for algebraic Riccati equations (Abels &
//! Benner 1999, SLICOT BB01AD / BB02AD; numbered as in Benner, Laub & Mehrmann 1995 and
//! SciPy's `scipy/linalg/tests/test_solvers.py`), built from their published definitions
//! with the default parameters, plus SciPy's generalised (`E`, `S`) examples. Shared by
//! the tests and the benches (`#[path]` include). The five large data-file examples
//! (CAREX 6, 15, 18, 19, 20) are read from `tests/data/*.txt` (sparse triplets exported
//! from SciPy's `.npz` files).
#![allow(
    dead_code,
    clippy::unreadable_literal,
    clippy::too_many_lines,
    clippy::needless_pass_by_value,
    clippy::manual_midpoint
)]

use control::Equation;
use control::riccati::RiccatiProblem;
use faer::Mat;

/// What the published definition says about a stabilising solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Expect {
    /// A stabilising solution exists.
    Solvable,
    /// No stabilising solution exists (closed-loop eigenvalues on the stability boundary
    /// for the default parameter); the solver must return an error.
    NoStabilisingSolution,
    /// The stabilising solution has `R + BᵀXB` indefinite (DARE): outside the well-posed
    /// class `R + BᵀXB ≻ 0`, so the solver must refuse it.
    IndefiniteGain,
}

/// One benchmark problem.
pub struct Benchmark {
    /// `"CAREX 7"`, `"DAREX 4 (S)"`, ...
    pub name: String,
    /// Continuous or discrete.
    pub equation: Equation,
    /// Problem data.
    pub a: Mat<f64>,
    /// Problem data.
    pub b: Mat<f64>,
    /// Problem data.
    pub q: Mat<f64>,
    /// Problem data.
    pub r: Mat<f64>,
    /// Cross term.
    pub s: Option<Mat<f64>>,
    /// Descriptor.
    pub e: Option<Mat<f64>>,
    /// The published (closed-form) solution, where there is one.
    pub solution: Option<Mat<f64>>,
    /// Whether a stabilising solution exists.
    pub expect: Expect,
}

impl Benchmark {
    /// The problem as the solvers take it.
    pub fn problem(&self) -> RiccatiProblem<'_> {
        let mut p =
            RiccatiProblem::new(self.a.as_ref(), self.b.as_ref(), self.q.as_ref(), self.r.as_ref());
        if let Some(s) = &self.s {
            p = p.with_cross(s.as_ref());
        }
        if let Some(e) = &self.e {
            p = p.with_descriptor(e.as_ref());
        }
        p
    }

    /// A continuous problem without published solution.
    pub fn carex_like(a: Mat<f64>, b: Mat<f64>, q: Mat<f64>, r: Mat<f64>) -> Self {
        Self::new("scalable", Equation::Continuous, a, b, q, r)
    }

    /// A discrete problem without published solution.
    pub fn discrete(name: &str, a: Mat<f64>, b: Mat<f64>, q: Mat<f64>, r: Mat<f64>) -> Self {
        Self::new(name, Equation::Discrete, a, b, q, r)
    }

    /// Number of states.
    pub fn n(&self) -> usize {
        self.a.nrows()
    }

    fn new(
        name: &str,
        equation: Equation,
        a: Mat<f64>,
        b: Mat<f64>,
        q: Mat<f64>,
        r: Mat<f64>,
    ) -> Self {
        Self {
            name: name.to_owned(),
            equation,
            a,
            b,
            q,
            r,
            s: None,
            e: None,
            solution: None,
            expect: Expect::Solvable,
        }
    }

    fn solution(mut self, x: Mat<f64>) -> Self {
        self.solution = Some(x);
        self
    }

    fn cross(mut self, s: Mat<f64>) -> Self {
        self.s = Some(s);
        self
    }

    fn descriptor(mut self, e: Mat<f64>) -> Self {
        self.e = Some(e);
        self
    }

    fn indefinite_gain(mut self) -> Self {
        self.expect = Expect::IndefiniteGain;
        self
    }

    fn unsolvable(mut self) -> Self {
        self.expect = Expect::NoStabilisingSolution;
        self
    }
}

/// Row-major literal.
fn m(rows: usize, cols: usize, data: &[f64]) -> Mat<f64> {
    assert_eq!(data.len(), rows * cols);
    Mat::from_fn(rows, cols, |i, j| data[i * cols + j])
}

fn diag(d: &[f64]) -> Mat<f64> {
    Mat::from_fn(d.len(), d.len(), |i, j| if i == j { d[i] } else { 0.0 })
}

fn eye(n: usize) -> Mat<f64> {
    Mat::identity(n, n)
}

fn scale(a: Mat<f64>, s: f64) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] * s)
}

/// `V diag(f(λ)) Vᵀ` for a symmetric `a`: closed forms of problems whose data commute.
fn symmetric_function(a: &Mat<f64>, f: impl Fn(f64) -> f64) -> Mat<f64> {
    let evd = a.self_adjoint_eigen(faer::Side::Lower).unwrap();
    let v = evd.U();
    let s = evd.S();
    let n = a.nrows();
    let d = Mat::from_fn(n, n, |i, j| if i == j { f(s[i]) } else { 0.0 });
    v * d * v.transpose()
}

/// Parses the sparse-triplet data files.
fn load(text: &str) -> std::collections::HashMap<String, Mat<f64>> {
    let mut out = std::collections::HashMap::new();
    let mut lines = text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    while let Some(header) = lines.next() {
        let mut it = header.split_whitespace();
        let name = it.next().unwrap().to_owned();
        let rows: usize = it.next().unwrap().parse().unwrap();
        let cols: usize = it.next().unwrap().parse().unwrap();
        let nnz: usize = it.next().unwrap().parse().unwrap();
        let mut mat = Mat::zeros(rows, cols);
        for _ in 0..nnz {
            let line = lines.next().unwrap();
            let mut it = line.split_whitespace();
            let i: usize = it.next().unwrap().parse().unwrap();
            let j: usize = it.next().unwrap().parse().unwrap();
            let v: f64 = it.next().unwrap().parse().unwrap();
            mat[(i, j)] = v;
        }
        out.insert(name, mat);
    }
    out
}

fn from_file(name: &str, equation: Equation, text: &str) -> Benchmark {
    let mut d = load(text);
    let mut take = |k: &str| d.remove(k).unwrap();
    let (a, b, q, r) = (take("A"), take("B"), take("Q"), take("R"));
    let mut bm = Benchmark::new(name, equation, a, b, q, r);
    bm.s = d.remove("S");
    bm
}

const C: Equation = Equation::Continuous;
const D: Equation = Equation::Discrete;

/// CAREX 1–20 with the default parameters.
pub fn carex() -> Vec<Benchmark> {
    let mut v = Vec::new();
    // 1 (BB01 1.1, Laub 1979 Ex. 1): X = [[2, 1], [1, 2]].
    v.push(
        Benchmark::new(
            "CAREX 1",
            C,
            m(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            m(2, 1, &[0.0, 1.0]),
            diag(&[1.0, 2.0]),
            eye(1),
        )
        .solution(m(2, 2, &[2.0, 1.0, 1.0, 2.0])),
    );
    // 2 (1.2, uncontrollable-unobservable data).
    v.push(Benchmark::new(
        "CAREX 2",
        C,
        m(2, 2, &[4.0, 3.0, -4.5, -3.5]),
        m(2, 1, &[1.0, -1.0]),
        m(2, 2, &[9.0, 6.0, 6.0, 4.0]),
        eye(1),
    ));
    // 3 (1.3, L-1011 aircraft).
    v.push(Benchmark::new(
        "CAREX 3",
        C,
        m(
            4,
            4,
            &[
                0.0, 1.0, 0.0, 0.0, 0.0, -1.89, 0.39, -5.53, 0.0, -0.034, -2.98, 2.43, 0.034,
                -0.0011, -0.99, -0.21,
            ],
        ),
        m(4, 2, &[0.0, 0.0, 0.36, -1.6, -0.95, -0.032, 0.03, 0.0]),
        m(
            4,
            4,
            &[
                2.313, 2.727, 0.688, 0.023, 2.727, 4.271, 1.148, 0.323, 0.688, 1.148, 0.313, 0.102,
                0.023, 0.323, 0.102, 0.083,
            ],
        ),
        eye(2),
    ));
    // 4 (1.4, binary distillation column).
    let a4 = m(
        8,
        8,
        &[
            -0.991, 0.529, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, //
            0.522, -1.051, 0.596, 0.0, 0.0, 0.0, 0.0, 0.0, //
            0.0, 0.522, -1.118, 0.596, 0.0, 0.0, 0.0, 0.0, //
            0.0, 0.0, 0.522, -1.548, 0.718, 0.0, 0.0, 0.0, //
            0.0, 0.0, 0.0, 0.922, -1.64, 0.799, 0.0, 0.0, //
            0.0, 0.0, 0.0, 0.0, 0.922, -1.721, 0.901, 0.0, //
            0.0, 0.0, 0.0, 0.0, 0.0, 0.922, -1.823, 1.021, //
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.922, -1.943,
        ],
    );
    let b4t = [
        [3.84, 4.00, 37.60, 3.08, 2.36, 2.88, 3.08, 3.00],
        [-2.88, -3.04, -2.80, -2.32, -3.32, -3.82, -4.12, -3.96],
    ];
    let b4 = Mat::from_fn(8, 2, |i, j| b4t[j][i] * 0.001);
    let q4 = m(
        8,
        8,
        &[
            1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.1, //
            0.0, 1.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, //
            0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.0, 0.0, //
            0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, //
            0.5, 0.1, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, //
            0.0, 0.0, 0.5, 0.0, 0.0, 0.1, 0.0, 0.0, //
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0, //
            0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1,
        ],
    );
    v.push(Benchmark::new("CAREX 4", C, a4, b4, q4, eye(2)));
    // 5 (1.5, tubular ammonia reactor).
    let a5 = m(
        9,
        9,
        &[
            -4.019, 5.120, 0., 0., -2.082, 0., 0., 0., 0.870, //
            -0.346, 0.986, 0., 0., -2.340, 0., 0., 0., 0.970, //
            -7.909, 15.407, -4.069, 0., -6.450, 0., 0., 0., 2.680, //
            -21.816, 35.606, -0.339, -3.870, -17.800, 0., 0., 0., 7.390, //
            -60.196, 98.188, -7.907, 0.340, -53.008, 0., 0., 0., 20.400, //
            0., 0., 0., 0., 94.000, -147.200, 0., 53.200, 0., //
            0., 0., 0., 0., 0., 94.000, -147.200, 0., 0., //
            0., 0., 0., 0., 0., 12.800, 0.000, -31.600, 0., //
            0., 0., 0., 0., 12.800, 0.000, 0.000, 18.800, -31.600,
        ],
    );
    let b5 = m(
        9,
        3,
        &[
            0.010, -0.011, -0.151, 0.003, -0.021, 0.000, 0.009, -0.059, 0.000, 0.024, -0.162,
            0.000, 0.068, -0.445, 0.000, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0,
        ],
    );
    v.push(Benchmark::new("CAREX 5", C, a5, b5, eye(9), eye(3)));
    // 6 (1.6, J-100 jet engine), from data.
    v.push(from_file("CAREX 6", C, include_str!("../data/carex06.txt")));
    // 7 (2.1, ε = 1e-6): (A, B) unstabilisable as ε → 0; published X.
    let eps = 1e-6_f64;
    let t = (1.0 + eps * eps).sqrt();
    let x12 = 1.0 / (2.0 + t);
    let x7 =
        m(2, 2, &[(1.0 + t) / eps / eps, x12, x12, (1.0 - eps * x12) * (1.0 + eps * x12) / 4.0]);
    v.push(
        Benchmark::new(
            "CAREX 7",
            C,
            diag(&[1.0, -2.0]),
            m(2, 1, &[eps, 0.0]),
            m(2, 2, &[1.0; 4]),
            eye(1),
        )
        .solution(x7),
    );
    // 8 (2.2, ε = 1e-6): R singular as ε → 0.
    v.push(Benchmark::new(
        "CAREX 8",
        C,
        diag(&[-0.1, -0.02]),
        m(2, 2, &[0.1, 0.0, 0.001, 0.01]),
        m(2, 2, &[100.0, 1000.0, 1000.0, 10000.0]),
        m(2, 2, &[1.0 + 1e-6, 1.0, 1.0, 1.0]),
    ));
    // 9 (2.3, ε = 1e6): ill-conditioned as ε → ∞; X = [[√(1+2ε)/ε, 1], [1, √(1+2ε)]].
    let eps = 1e6_f64;
    let t = (1.0 + 2.0 * eps).sqrt();
    v.push(
        Benchmark::new(
            "CAREX 9",
            C,
            m(2, 2, &[0.0, eps, 0.0, 0.0]),
            m(2, 1, &[0.0, 1.0]),
            eye(2),
            eye(1),
        )
        .solution(m(2, 2, &[t / eps, 1.0, 1.0, t])),
    );
    // 10 (2.4, ε = 1e-7): ill-conditioned Hamiltonian; symmetric A, B = Q = R = I gives
    // X = A + (A² + I)^½.
    let a10 = m(2, 2, &[1.0000001, 1.0, 1.0, 1.0000001]);
    let x10 = symmetric_function(&a10, |l| l + (l * l + 1.0).sqrt());
    v.push(Benchmark::new("CAREX 10", C, a10, eye(2), eye(2), eye(2)).solution(x10));
    // 11 (2.5, ε = 0): H∞ problem, Hamiltonian eigenvalues ±ε ± i; X = [[2, 1], [1, 1]]
    // has closed-loop poles −ε ± i, so at the default ε = 0 there is no stabilising
    // solution.
    v.push(carex11(0.0).unsolvable());
    // 12 (2.6, ε = 1e6): increasingly badly scaled Hamiltonian.
    let v12 = m(3, 3, &[1.0, -2.0, -2.0, -2.0, 1.0, -2.0, -2.0, -2.0, 1.0]);
    let q12 = scale(&v12 * diag(&[1e-6, 1.0, 1e6]) * &v12, 1.0 / 9.0);
    v.push(Benchmark::new(
        "CAREX 12",
        C,
        scale(m(3, 3, &[7e6, 2e6, 0.0, 2e6, 6e6, -2e6, 0.0, -2e6, 5e6]), 1.0 / 3.0),
        eye(3),
        q12,
        scale(eye(3), 1e6),
    ));
    // 13 (2.7, ε = 1e-6): magnetic tape control.
    v.push(Benchmark::new(
        "CAREX 13",
        C,
        m(
            4,
            4,
            &[
                0.0, 0.4, 0.0, 0.0, 0.0, 0.0, 0.345, 0.0, 0.0, -0.524e6, -0.465e6, 0.262e6, 0.0,
                0.0, 0.0, -1e6,
            ],
        ),
        m(4, 1, &[0.0, 0.0, 0.0, 1e6]),
        diag(&[1.0, 0.0, 1.0, 0.0]),
        eye(1),
    ));
    // 14 (2.8, ε = 1e-6): poor separation of the closed-loop spectrum.
    v.push(carex14(1e-6));
    // 15 (2.9), from data.
    v.push(from_file("CAREX 15", C, include_str!("../data/carex15.txt")));
    // 16 (3.1 in SciPy's encoding, n = 64): symmetric A, B = Q = R = I.
    let n = 64;
    let a16 = Mat::from_fn(n, n, |i, j| {
        let mut x = 0.0;
        if i == j {
            x -= 2.0;
        }
        if i == j + 1 || j == i + 1 {
            x += 1.0;
        }
        if (i == 0 && j == n - 1) || (i == n - 1 && j == 0) {
            x += 1.0;
        }
        x
    });
    let x16 = symmetric_function(&a16, |l| l + (l * l + 1.0).sqrt());
    v.push(Benchmark::new("CAREX 16", C, a16, eye(n), eye(n), eye(n)).solution(x16));
    // 17 (n = 21): Laub 1979 Ex. 6, ill-conditioned.
    let n = 21;
    v.push(Benchmark::new(
        "CAREX 17",
        C,
        Mat::from_fn(n, n, |i, j| if j == i + 1 { 1.0 } else { 0.0 }),
        Mat::from_fn(n, 1, |i, _| if i == n - 1 { 1.0 } else { 0.0 }),
        Mat::from_fn(n, n, |i, j| if i == 0 && j == 0 { 1.0 } else { 0.0 }),
        eye(1),
    ));
    // 18–20 (4.x), from data.
    v.push(from_file("CAREX 18", C, include_str!("../data/carex18.txt")));
    v.push(from_file("CAREX 19", C, include_str!("../data/carex19.txt")));
    v.push(from_file("CAREX 20", C, include_str!("../data/carex20.txt")));
    v
}

/// CAREX 11 with parameter ε: stabilising iff ε > 0, X = [[2, 1], [1, 1]].
pub fn carex11(eps: f64) -> Benchmark {
    Benchmark::new(
        "CAREX 11",
        C,
        m(2, 2, &[3.0 - eps, 1.0, 4.0, 2.0 - eps]),
        m(2, 1, &[1.0, 1.0]),
        m(2, 2, &[4.0 * eps - 11.0, 2.0 * eps - 5.0, 2.0 * eps - 5.0, 2.0 * eps - 2.0]),
        eye(1),
    )
    .solution(m(2, 2, &[2.0, 1.0, 1.0, 1.0]))
}

/// CAREX 14 with parameter ε (closed-loop pole near −ε²/2).
pub fn carex14(eps: f64) -> Benchmark {
    Benchmark::new(
        "CAREX 14",
        C,
        m(
            4,
            4,
            &[-eps, 1.0, 0.0, 0.0, -1.0, -eps, 0.0, 0.0, 0.0, 0.0, eps, 1.0, 0.0, 0.0, -1.0, eps],
        ),
        m(4, 1, &[1.0; 4]),
        m(4, 4, &[1.0; 16]),
        eye(1),
    )
}

/// DAREX 1–15 with the default parameters; DAREX 4 both with its published cross term
/// and without it (as SciPy's tests use it).
pub fn darex() -> Vec<Benchmark> {
    let mut v = Vec::new();
    v.push(Benchmark::new(
        "DAREX 1",
        D,
        m(2, 2, &[4.0, 3.0, -4.5, -3.5]),
        m(2, 1, &[1.0, -1.0]),
        m(2, 2, &[9.0, 6.0, 6.0, 4.0]),
        eye(1),
    ));
    v.push(Benchmark::new(
        "DAREX 2",
        D,
        diag(&[0.9512, 0.9048]),
        m(2, 2, &[4.877, 4.877, -1.1895, 3.569]),
        diag(&[0.005, 0.02]),
        diag(&[1.0 / 3.0, 3.0]),
    ));
    // 3 (BB02 1.1, Van Dooren 1981): singular R; X = I.
    v.push(
        Benchmark::new(
            "DAREX 3",
            D,
            m(2, 2, &[2.0, -1.0, 1.0, 0.0]),
            m(2, 1, &[1.0, 0.0]),
            diag(&[0.0, 1.0]),
            m(1, 1, &[0.0]),
        )
        .solution(eye(2)),
    );
    // 4 (BB02 1.2, Ionescu & Weiss 1992): singular R, nonzero S, indefinite Q. With its
    // S the stabilising solution has R + BᵀXB indefinite (eigenvalues −568, 0.26, as
    // SciPy's answer confirms), outside the class R + BᵀXB ≻ 0.
    let a4 = m(2, 2, &[0.0, 1.0, 0.0, -1.0]);
    let b4 = m(2, 2, &[1.0, 0.0, 2.0, 1.0]);
    let q4 = scale(m(2, 2, &[-4.0, -4.0, -4.0, 7.0]), 1.0 / 11.0);
    let r4 = m(2, 2, &[9.0, 3.0, 3.0, 1.0]);
    v.push(
        Benchmark::new("DAREX 4 (S)", D, a4.clone(), b4.clone(), q4.clone(), r4.clone())
            .cross(m(2, 2, &[3.0, 1.0, -1.0, 7.0]))
            .indefinite_gain(),
    );
    v.push(Benchmark::new("DAREX 4", D, a4, b4, q4, r4));
    // 5 (BB02 1.3, Jonckheere 1981): X = [[1, 2], [2, 2 + √5]].
    v.push(
        Benchmark::new(
            "DAREX 5",
            D,
            m(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            m(2, 1, &[0.0, 1.0]),
            m(2, 2, &[1.0, 2.0, 2.0, 4.0]),
            eye(1),
        )
        .solution(m(2, 2, &[1.0, 2.0, 2.0, 2.0 + 5f64.sqrt()])),
    );
    v.push(Benchmark::new(
        "DAREX 6",
        D,
        m(
            4,
            4,
            &[
                0.998, 0.067, 0.0, 0.0, -0.067, 0.998, 0.0, 0.0, 0.0, 0.0, 0.998, 0.153, 0.0, 0.0,
                -0.153, 0.998,
            ],
        ),
        m(4, 2, &[0.0033, 0.0200, 0.1000, -0.0007, 0.0400, 0.0073, -0.0028, 0.1000]),
        m(
            4,
            4,
            &[
                1.87, 0.0, 0.0, -0.244, 0.0, 0.744, 0.205, 0.0, 0.0, 0.205, 0.589, 0.0, -0.244,
                0.0, 0.0, 1.048,
            ],
        ),
        eye(2),
    ));
    v.push(Benchmark::new(
        "DAREX 7",
        D,
        m(
            4,
            4,
            &[
                0.984750, -0.079903, 0.0009054, -0.0010765, 0.041588, 0.998990, -0.0358550,
                0.0126840, -0.546620, 0.044916, -0.3299100, 0.1931800, 2.662400, -0.100450,
                -0.9245500, -0.2632500,
            ],
        ),
        m(
            4,
            2,
            &[
                0.0037112, 0.0007361, -0.0870510, 9.3411e-6, -1.198440, -4.1378e-4, -3.192700,
                9.2535e-4,
            ],
        ),
        scale(eye(4), 1e-2),
        eye(2),
    ));
    v.push(Benchmark::new(
        "DAREX 8",
        D,
        m(
            4,
            4,
            &[
                -0.6, -2.2, -3.6, -5.4000180, 1.0, 0.6, 0.8, 3.3999820, 0.0, 1.0, 1.8, 3.7999820,
                0.0, 0.0, 0.0, -0.9999820,
            ],
        ),
        m(
            4,
            4,
            &[1.0, -1.0, -1.0, -1.0, 0.0, 1.0, -1.0, -1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 1.0],
        ),
        m(
            4,
            4,
            &[2.0, 1.0, 3.0, 6.0, 1.0, 2.0, 2.0, 5.0, 3.0, 2.0, 6.0, 11.0, 6.0, 5.0, 11.0, 22.0],
        ),
        eye(4),
    ));
    v.push(Benchmark::new(
        "DAREX 9",
        D,
        scale(
            m(
                5,
                5,
                &[
                    95.4070, 1.9643, 0.3597, 0.0673, 0.0190, 40.8490, 41.3170, 16.0840, 4.4679,
                    1.1971, 12.2170, 26.3260, 36.1490, 15.9300, 12.3830, 4.1118, 12.8580, 27.2090,
                    21.4420, 40.9760, 0.1305, 0.5808, 1.8750, 3.6162, 94.2800,
                ],
            ),
            0.01,
        ),
        scale(
            m(
                5,
                2,
                &[
                    0.0434, -0.0122, 2.6606, -1.0453, 3.7530, -5.5100, 3.6076, -6.6000, 0.4617,
                    -0.9148,
                ],
            ),
            0.01,
        ),
        eye(5),
        eye(2),
    ));
    // 10 (BB02 1.9 without S).
    let a10 = Mat::from_fn(6, 6, |i, j| if j == i + 1 && i != 2 { 1.0 } else { 0.0 });
    let b10 =
        Mat::from_fn(6, 2, |i, j| if (i == 2 && j == 0) || (i == 5 && j == 1) { 1.0 } else { 0.0 });
    let q10 = m(
        6,
        6,
        &[
            1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0, //
            0.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0,
        ],
    );
    v.push(Benchmark::new("DAREX 10", D, a10, b10, q10, diag(&[3.0, 1.0])));
    let a11 = scale(
        m(
            9,
            9,
            &[
                870.1, 135.0, 11.59, 0.5014, -37.22, 0.3484, 0.0, 4.242, 7.249, //
                76.55, 897.4, 12.72, 0.5504, -40.16, 0.3743, 0.0, 4.53, 7.499, //
                -127.2, 357.5, 817.0, 1.455, -102.8, 0.987, 0.0, 11.85, 18.72, //
                -363.5, 633.9, 74.91, 796.6, -273.5, 2.653, 0.0, 31.72, 48.82, //
                -960.0, 1645.9, -128.9, -5.597, 71.42, 7.108, 0.0, 84.52, 125.9, //
                -664.4, 112.96, -88.89, -3.854, 84.47, 13.6, 0.0, 144.3, 101.6, //
                -410.2, 693.0, -54.71, -2.371, 66.49, 12.49, 0.1063, 99.97, 69.67, //
                -179.9, 301.7, -23.93, -1.035, 60.59, 22.16, 0.0, 213.9, 35.54, //
                -345.1, 580.4, -45.96, -1.989, 105.6, 19.86, 0.0, 219.1, 215.2,
            ],
        ),
        0.001,
    );
    let b11 = scale(
        m(
            9,
            3,
            &[
                4.7600, -0.5701, -83.6800, 0.8790, -4.7730, -2.7300, 1.4820, -13.1200, 8.8760,
                3.8920, -35.1300, 24.8000, 10.3400, -92.7500, 66.8000, 7.2030, -61.5900, 38.3400,
                4.4540, -36.8300, 20.2900, 1.9710, -15.5400, 6.9370, 3.7730, -30.2800, 14.6900,
            ],
        ),
        0.001,
    );
    v.push(Benchmark::new(
        "DAREX 11",
        D,
        a11,
        b11,
        diag(&[50.0, 0.0, 0.0, 0.0, 50.0, 0.0, 0.0, 0.0, 0.0]),
        eye(3),
    ));
    // 12 (ε = 1e6): X = diag(1, 1 + ε²).
    v.push(
        Benchmark::new(
            "DAREX 12",
            D,
            m(2, 2, &[0.0, 1e6, 0.0, 0.0]),
            m(2, 1, &[0.0, 1.0]),
            eye(2),
            eye(1),
        )
        .solution(diag(&[1.0, 1.0 + 1e12])),
    );
    // 13: symmetric A, B = I, Q = R = 1e6 I: per eigenvalue λ of A the scalar DARE
    // x = λ²x − λ²x²/(r + x) + q, x = (−c + √(c² + 4qr))/2 with c = r − λ²r − q.
    let a13 = scale(m(3, 3, &[16.0, 10.0, -2.0, 10.0, 13.0, -8.0, -2.0, -8.0, 7.0]), 1.0 / 9.0);
    let x13 = symmetric_function(&a13, |l| {
        let (q, r) = (1e6, 1e6);
        let c = r - l * l * r - q;
        (-c + (c * c + 4.0 * q * r).sqrt()) / 2.0
    });
    v.push(
        Benchmark::new("DAREX 13", D, a13, eye(3), scale(eye(3), 1e6), scale(eye(3), 1e6))
            .solution(x13),
    );
    v.push(Benchmark::new(
        "DAREX 14",
        D,
        m(
            4,
            4,
            &[
                1.0 - 1e-8,
                0.0,
                0.0,
                0.0,
                1.0,
                0.0,
                0.0,
                0.0,
                0.0,
                1.0,
                0.0,
                0.0,
                0.0,
                0.0,
                1.0,
                0.0,
            ],
        ),
        m(4, 1, &[1e-8, 0.0, 0.0, 0.0]),
        diag(&[0.0, 0.0, 0.0, 1.0]),
        m(1, 1, &[0.25]),
    ));
    let n = 100;
    v.push(Benchmark::new(
        "DAREX 15",
        D,
        Mat::from_fn(n, n, |i, j| if j == i + 1 { 1.0 } else { 0.0 }),
        Mat::from_fn(n, 1, |i, _| if i == n - 1 { 1.0 } else { 0.0 }),
        eye(n),
        eye(1),
    ));
    v
}

/// SciPy's generalised examples: two random 3-state problems with descriptor `E`
/// (with `S = 0` and `S = 1`), for both equations, and the user-reported 8-state DARE
/// with a cross term (gh PR-6616).
pub fn generalized() -> Vec<Benchmark> {
    let a = m(
        3,
        3,
        &[
            2.769230e-01,
            8.234578e-01,
            9.502220e-01,
            4.617139e-02,
            6.948286e-01,
            3.444608e-02,
            9.713178e-02,
            3.170995e-01,
            4.387444e-01,
        ],
    );
    let b = m(
        3,
        2,
        &[3.815585e-01, 1.868726e-01, 7.655168e-01, 4.897644e-01, 7.951999e-01, 4.455862e-01],
    );
    let e = m(
        3,
        3,
        &[
            6.463130e-01,
            2.760251e-01,
            1.626117e-01,
            7.093648e-01,
            6.797027e-01,
            1.189977e-01,
            7.546867e-01,
            6.550980e-01,
            4.983641e-01,
        ],
    );
    let mut v = Vec::new();
    for (eq, label) in [(C, "generalised CARE"), (D, "generalised DARE")] {
        for (s, tag) in [(0.0, "S = 0"), (1.0, "S = 1")] {
            v.push(
                Benchmark::new(
                    &format!("{label} ({tag})"),
                    eq,
                    a.clone(),
                    b.clone(),
                    eye(3),
                    eye(2),
                )
                .descriptor(e.clone())
                .cross(Mat::from_fn(3, 2, |_, _| s)),
            );
        }
    }
    v.push(from_file("generalised DARE 2017 (S)", D, include_str!("../data/gendare_2017.txt")));
    v
}

/// Deterministic uniform numbers in `[−0.5, 0.5)` (the 32-bit LCG of Numerical Recipes),
/// reproduced exactly by `benches/scipy_riccati.py`.
pub struct Lcg(u32);

impl Lcg {
    /// Starts from `seed`.
    pub fn new(seed: u32) -> Self {
        Self(seed)
    }

    /// The next number.
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        f64::from(self.0) / 4_294_967_296.0 - 0.5
    }
}

/// The scalable benchmark problem of the speed comparison with SciPy: `n` states,
/// `m = max(1, n/10)` inputs, `A = c·U/√n` with `U` uniform in `[−0.5, 0.5)` (column-major
/// from [`Lcg`] seeded 1), `c = 3` (continuous) or `c = 4` (discrete), so that both have
/// unstable modes, `B` from the same stream, `Q = I`, `R = I`.
pub fn scalable(n: usize, discrete: bool) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let m = (n / 10).max(1);
    let mut rng = Lcg::new(1);
    let c = if discrete { 4.0 } else { 3.0 } / (n as f64).sqrt();
    let mut a = Mat::zeros(n, n);
    for j in 0..n {
        for i in 0..n {
            a[(i, j)] = c * rng.next();
        }
    }
    let mut b = Mat::zeros(n, m);
    for j in 0..m {
        for i in 0..n {
            b[(i, j)] = rng.next();
        }
    }
    (a, b, eye(n), eye(m))
}
