//! `cooparm`: optimal sliding mode control of cooperative robot arms.
//!
//! The binary only parses arguments, reads configuration and prints or writes
//! results; the work is done by the crates under `crates/`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use dlcc::scenario::ControllerKind;
use dlcc::simulate::TimingKind;

use named_arg::named;

/// `println!` that ends the program quietly when stdout is closed (e.g. piped
/// into `head`) instead of panicking on the broken pipe.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let mut out = std::io::stdout().lock();
        if let Err(e) = writeln!(out, $($arg)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                std::process::exit(0);
            }
        }
    }};
}

mod drive_cli;
mod experiment;
mod info;
mod layout_cli;
mod link_cli;
mod named_arg;
mod signals;

/// Optimal sliding mode control (OSMC-SDRE) of cooperative robot arms.
#[derive(Parser)]
#[command(name = "cooparm", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the robot model: chains, joints, masses, inertias, limits, friction.
    Info {
        /// A URDF file to describe instead of the embedded Scout.
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// End-effector links of the URDF, comma-separated (default: every leaf link).
        #[arg(long, value_delimiter = ',')]
        ee: Vec<String>,
        /// A joint to hold fixed, `JOINT` (at 0 clamped into its limits) or
        /// `JOINT=VALUE` (rad or m); repeatable. Joints on no chain to an end
        /// effector are locked anyway.
        #[arg(long = "lock", value_parser = lock_arg)]
        locks: Vec<String>,
    },
    /// One closed-loop simulation along the configured path; prints a summary
    /// and records every step to MCAP.
    Simulate {
        /// The controller.
        #[arg(long, default_value = "osmc", value_parser = named::<ControllerKind>())]
        controller: ControllerKind,
        /// Payload mass in kg (default: the configuration's payload.mass).
        #[arg(long)]
        payload: Option<f64>,
        /// The timing model (default: the configuration's first).
        #[arg(long, value_parser = named::<TimingKind>())]
        timing: Option<TimingKind>,
        /// A TOML configuration (`cooparm config --print` writes the defaults).
        #[arg(long)]
        config: Option<PathBuf>,
        /// The MCAP file to write (default: the configuration's output.mcap).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The dynamic load carrying capacity (Fig. 8) of OSMC and SDRE, both timing
    /// models; prints the table and records the trials to MCAP.
    Dlcc {
        /// A TOML configuration (default: the paper's scenario on the Scout).
        #[arg(long)]
        config: Option<PathBuf>,
        /// The MCAP file to write (default: the configuration's output.mcap).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The Foxglove layout of the configured robot's `simulate` recordings
    /// (docs/foxglove-layout.json is the Scout's): prints it, or writes `--out`.
    Layout {
        /// A TOML configuration (default: the Scout).
        #[arg(long)]
        config: Option<PathBuf>,
        /// The JSON file to write (default: print it).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The configuration: `--print` writes the full default file.
    Config {
        /// Print the default configuration (TOML, every key with its default).
        #[arg(long)]
        print: bool,
        /// Check a configuration file instead.
        #[arg(long)]
        check: Option<PathBuf>,
    },
    /// Emulate the robot's Arduino Due on a pseudo-terminal until Ctrl-C (or SIGTERM, SIGHUP).
    Emulate {
        /// Faults to inject, e.g. `flip=0.01,delay=2ms,stall=500ms@3s,disconnect@5s`
        /// (grammar in crates/due-link/src/faults.rs).
        #[arg(long, default_value = "")]
        faults: String,
        /// Seed of the fault and noise generators.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// ADC noise, +-counts (uniform).
        #[arg(long, default_value_t = 0)]
        adc_noise: u16,
    },
    /// Drive the robot's Arduino Due (or `cooparm emulate`) in real time along the
    /// configured path: a 2 s homing move to the path's start, then the path.
    Drive {
        /// Serial port path, or "auto" to find the Due by USB VID:PID 2341:003E.
        #[arg(long, default_value = "auto")]
        port: String,
        /// The controller (with Table IV's weights the SDRE loop is unstable at
        /// any rate a serial link can run: docs/scenario.md).
        #[arg(long, default_value = "osmc", value_parser = named::<ControllerKind>())]
        controller: ControllerKind,
        /// Loop rate (Hz), at most 1000.
        #[arg(long, default_value_t = 200.0)]
        rate: f64,
        /// The payload the robot carries (kg); the emulator carries none.
        #[arg(long, default_value_t = 0.0)]
        payload: f64,
        /// SDRE weights: "configured" (Table IV by default; refused when its
        /// closed loop is too fast for the rate) or "rate-limited" (R scaled up
        /// until the fastest pole is at |p| T = 0.3; not the paper's weights).
        #[arg(long, default_value = "configured")]
        sdre_weights: String,
        /// A TOML configuration (path, controller settings, payload).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Record every step to this MCAP file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// List the serial ports with their USB VID:PID.
    Ports,
}

/// A `--lock` argument, checked by the configuration's rule for `[robot]
/// lock` and kept as written.
fn lock_arg(arg: &str) -> Result<String, String> {
    dlcc::config::parse_lock(arg).map(|_| arg.to_string())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info { urdf, ee, locks } => info::run(urdf.as_deref(), &ee, &locks),
        Command::Simulate {
            controller,
            payload,
            timing,
            config,
            out,
        } => experiment::simulate(
            controller,
            payload,
            timing,
            config.as_deref(),
            out.as_deref(),
        ),
        Command::Dlcc { config, out } => experiment::dlcc(config.as_deref(), out.as_deref()),
        Command::Layout { config, out } => layout_cli::run(config.as_deref(), out.as_deref()),
        Command::Config { print, check } => experiment::config(print, check.as_deref()),
        Command::Emulate {
            faults,
            seed,
            adc_noise,
        } => link_cli::emulate(&faults, seed, adc_noise),
        Command::Ports => link_cli::ports(),
        Command::Drive {
            port,
            controller,
            rate,
            payload,
            sdre_weights,
            config,
            out,
        } => drive_cli::run(
            &port,
            controller,
            config.as_deref(),
            out.as_deref(),
            rate,
            payload,
            &sdre_weights,
        ),
    };
    if let Err(e) = &result {
        eprintln!("error: {e:#}");
    }
    // A run cancelled by a signal has written what it computed; its exit
    // status says which signal (signals.rs).
    match (signals::exit_code(), result) {
        (Some(code), _) => ExitCode::from(code),
        (None, Ok(())) => ExitCode::SUCCESS,
        (None, Err(_)) => ExitCode::FAILURE,
    }
}
