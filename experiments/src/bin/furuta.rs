//! The `furuta` command line; see [`experiments::cli`].

fn main() {
    std::process::exit(experiments::cli::main_with_args(std::env::args_os()));
}
