//! `cooparm layout`: the Foxglove layout of the configured robot's
//! recordings.

use std::io::Write as _;
use std::path::Path;

use anyhow::Context;
use dlcc::foxglove_layout::foxglove_layout;
use dlcc::output_file::OutputFile;

/// Prints the layout of the robot of `--config FILE` (default: the Scout),
/// or writes it to `out` (complete or not at all, as the MCAP is).
pub fn run(config_file: Option<&Path>, out: Option<&Path>) -> anyhow::Result<()> {
    let config = crate::experiment::load_config(config_file)?;
    let (robot, urdf) = config.robot.load()?;
    let root = scout_dyn::root_link(&urdf).context("the robot's URDF")?;
    let mut text = serde_json::to_string_pretty(&foxglove_layout(&robot, &root))?;
    text.push('\n');
    match out {
        None => {
            say!("{}", text.trim_end());
        }
        Some(path) => {
            let inputs = crate::experiment::inputs(config_file, &config);
            let (file_out, mut file) = OutputFile::create(path, inputs)?;
            file.write_all(text.as_bytes())
                .with_context(|| format!("writing {}", path.display()))?;
            let written = file_out.commit(file)?;
            say!("wrote {}", written.display());
        }
    }
    Ok(())
}
