//! The thesis's figures 3–19 re-drawn from our runs: which scenarios each draws and how
//! (response panels, friction panels, the estimate in commanded-torque units, a note where a
//! run diverged).

use crate::output::TimeSeries;
use crate::plot::{Figure, LineStyle, Panel, Series};
use crate::result::{ScenarioResult, Status};

pub(super) fn col(ts: &TimeSeries, name: &str) -> Vec<f64> {
    ts.column(name).map(<[f64]>::to_vec).unwrap_or_default()
}

/// The time-response panel of one run: position mode shows the arm angle (solid) and the
/// pendulum angle (dashed), velocity mode the arm speed (solid) and its reference (dashed),
/// as the thesis's figures do.
pub fn response_panel(result: &ScenarioResult, title: &str) -> Panel {
    let ts = &result.trace;
    let t = col(ts, "t");
    let velocity = result.summary.mode == crate::result::ModeKind::Velocity;
    let (a, b, la, lb, y) = if velocity {
        (col(ts, "phi_dot"), col(ts, "reference"), "arm speed", "reference", "rad/s")
    } else {
        (col(ts, "phi"), col(ts, "theta"), "arm angle", "pendulum angle", "rad")
    };
    Panel {
        title: title.to_owned(),
        x_label: "t (s)".into(),
        y_label: y.into(),
        series: vec![
            Series { label: la.into(), x: t.clone(), y: a, style: LineStyle::Solid },
            Series { label: lb.into(), x: t, y: b, style: LineStyle::Dashed },
        ],
    }
}

pub(super) fn friction_panel(
    ts: &TimeSeries,
    title: &str,
    columns: &[(&str, &str, LineStyle)],
) -> Panel {
    let t = col(ts, "t");
    Panel {
        title: title.to_owned(),
        x_label: "t (s)".into(),
        y_label: "N·m".into(),
        series: columns
            .iter()
            .map(|(c, label, style)| Series {
                label: (*label).into(),
                x: t.clone(),
                y: col(ts, c),
                style: *style,
            })
            .collect(),
    }
}

/// ` — diverged at t s (run stopped)` for a run the divergence rule stopped, else empty: a
/// figure of a diverged run says so instead of ending without a word.
fn diverged_note(r: &ScenarioResult) -> String {
    match (r.summary.status, r.summary.diverged_at) {
        (Status::Ok, _) => String::new(),
        (_, Some(t)) => format!(" — diverged at {t:.2} s (run stopped)"),
        _ => " — diverged (run stopped)".to_owned(),
    }
}

/// The §4.1 estimate against the true friction on one axis in one unit: the estimate is
/// computed from the commanded torque, so it is in commanded-torque units; the plant's
/// friction acts on the delivered torque (the actuator gain times the command), so it is
/// drawn divided by the scenario's actuator gain.
fn commanded_units_panel(r: &ScenarioResult) -> Panel {
    let gain = crate::registry::find(&r.summary.id).map_or(1.0, |s| s.actuator.gain);
    let ts = &r.trace;
    let t = col(ts, "t");
    let truth: Vec<f64> = col(ts, "friction").iter().map(|f| f / gain).collect();
    Panel {
        title: format!("{}{}", r.summary.id, diverged_note(r)),
        x_label: "t (s)".into(),
        y_label: "N·m of commanded torque".into(),
        series: vec![
            Series {
                label: "estimated (§4.1, from the command)".into(),
                x: t.clone(),
                y: col(ts, "friction_estimate"),
                style: LineStyle::Solid,
            },
            Series {
                label: format!("true friction / actuator gain {gain:.3}"),
                x: t,
                y: truth,
                style: LineStyle::Dashed,
            },
        ],
    }
}

/// A thesis figure: number, caption, and how to draw it from the results.
pub(super) struct ThesisFigure {
    pub(super) number: u32,
    pub(super) caption: &'static str,
    stem: &'static str,
    kind: FigureKind,
}

enum FigureKind {
    /// Responses of `<stem>-pos` (left) and `<stem>-vel` (right).
    Responses,
    /// Plant friction of `<stem>-pos` and `<stem>-vel`.
    PlantFriction,
    /// The §4.1 friction estimate of `<stem>-pos` and `<stem>-vel`.
    EstimatedFriction,
    /// Observer output and estimated friction of `<stem>-pos`: a run with compensation
    /// inactive and the observer alongside (left), the evaluation run (right).
    ObserverVersusEstimate,
}

pub(super) const THESIS_FIGURES: [ThesisFigure; 16] = [
    ThesisFigure {
        number: 3,
        caption: "Simulation without friction",
        stem: "sim-nofric",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 4,
        caption: "Simulation with static friction",
        stem: "sim-static",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 5,
        caption: "Static friction during the limit cycles",
        stem: "sim-static",
        kind: FigureKind::PlantFriction,
    },
    ThesisFigure {
        number: 6,
        caption: "Static friction compensated with the RLS-identified map",
        stem: "sim-static-rls",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 7,
        caption: "Simulation with Dahl friction",
        stem: "sim-dahl",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 8,
        caption: "Dahl friction during the limit cycles",
        stem: "sim-dahl",
        kind: FigureKind::PlantFriction,
    },
    ThesisFigure {
        number: 10,
        caption: "Dahl friction with observer compensation",
        stem: "sim-dahl-observer",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 11,
        caption: "Dahl friction with PI compensation",
        stem: "sim-dahl-pi",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 12,
        caption: "Dahl friction with friction feedback",
        stem: "sim-dahl-ffb",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 13,
        caption: "Virtual lab without friction compensation",
        stem: "lab-none",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 14,
        caption: "Estimated friction in the virtual lab",
        stem: "lab-none",
        kind: FigureKind::EstimatedFriction,
    },
    ThesisFigure {
        number: 15,
        caption: "Virtual lab with static friction compensation",
        stem: "lab-static",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 16,
        caption: "Virtual lab with PI control",
        stem: "lab-pi",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 17,
        caption: "Virtual lab with friction feedback",
        stem: "lab-ffb",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 18,
        caption: "Virtual lab with Dahl observer compensation",
        stem: "lab-dahl-observer",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 19,
        caption: "Dahl observer output and estimated friction, position mode",
        stem: "lab-dahl-observer",
        kind: FigureKind::ObserverVersusEstimate,
    },
];

pub(super) fn find<'a>(results: &'a [ScenarioResult], id: &str) -> Option<&'a ScenarioResult> {
    results.iter().find(|r| r.summary.id == id)
}

pub(super) fn thesis_figure(f: &ThesisFigure, results: &[ScenarioResult]) -> Option<Figure> {
    let pos = find(results, &format!("{}-pos", f.stem))?;
    let vel = find(results, &format!("{}-vel", f.stem))?;
    let panels = match f.kind {
        FigureKind::Responses => vec![
            response_panel(pos, &format!("{}: φ_ref = 0{}", pos.summary.id, diverged_note(pos))),
            response_panel(
                vel,
                &format!("{}: φ̇_ref = sin(−πt/10){}", vel.summary.id, diverged_note(vel)),
            ),
        ],
        FigureKind::PlantFriction => vec![
            friction_panel(
                &pos.trace,
                &pos.summary.id,
                &[("friction", "plant friction", LineStyle::Solid)],
            ),
            friction_panel(
                &vel.trace,
                &vel.summary.id,
                &[("friction", "plant friction", LineStyle::Solid)],
            ),
        ],
        FigureKind::EstimatedFriction => {
            vec![commanded_units_panel(pos), commanded_units_panel(vel)]
        }
        FigureKind::ObserverVersusEstimate => {
            // A third run: compensation off, the observer (identified parameters) alongside.
            let spec = crate::registry::find(&pos.summary.id).ok()?;
            let (_, passive) = crate::scenario::run_passive_observer(&spec).ok()?;
            vec![
                friction_panel(
                    &passive,
                    "compensation inactive",
                    &[
                        ("observer_estimate", "observer", LineStyle::Solid),
                        ("friction_estimate", "estimated friction", LineStyle::Dashed),
                    ],
                ),
                friction_panel(
                    &pos.trace,
                    "compensation active",
                    &[
                        ("observer_estimate", "observer", LineStyle::Solid),
                        ("friction_estimate", "estimated friction", LineStyle::Dashed),
                    ],
                ),
            ]
        }
    };
    Some(Figure { title: format!("Figure {}: {}", f.number, f.caption), panels, columns: 2 })
}
