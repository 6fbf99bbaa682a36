//! `feeddrive`: command-line front end; everything is in [`feeddrive::cli`] (one module per
//! command). Exit codes: 0 success, 2 error (1 is reserved for "discrepancy found").

fn main() -> std::process::ExitCode {
    feeddrive::cli::main()
}
