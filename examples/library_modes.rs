//! The README's library snippet, verbatim (`tests/readme_commands.rs` checks that it is): the
//! modes of the default drive with the table at 200 mm, each with its dominant motion.
//!
//! `cargo run --release --example library_modes`

use feeddrive::linear::{LinearDrive, LinearOptions};
use feeddrive::urdf::{self, UrdfOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = urdf::load("urdf/feed_drive.urdf", &UrdfOptions::default())?.model;
    let drive = LinearDrive::new(&model, &LinearOptions::default())?;
    let modes = drive.at(0.2)?.modes_below(1100.0)?; // table at 200 mm, modes below 1100 Hz
    for m in &modes.modes {
        println!("{:7.1} Hz  {}", m.freq_hz, m.dominant);
    }
    Ok(())
}
