//! `fmi-sim`: rust-fmi's command-line FMI master, its options and simulation taken from the
//! `fmi-sim` library as they are; this file only starts it and writes the result, as the
//! crate's own binary does (CSV to `-o FILE`, else a table on stdout).

use clap::Parser;

fn main() -> anyhow::Result<()> {
    let options = fmi_sim::options::FmiSimOptions::parse();
    env_logger::init();
    let (outputs, stats) = fmi_sim::simulate(&options)?;
    log::info!(
        "simulation finished at t = {:.1} after {} steps and {} events",
        stats.end_time,
        stats.num_steps,
        stats.num_events
    );
    match &options.output_file {
        Some(path) => {
            let file = std::fs::File::create(path)?;
            arrow::csv::writer::WriterBuilder::new()
                .with_delimiter(options.separator as u8)
                .with_header(true)
                .build(file)
                .write(&outputs)?;
        }
        None => println!(
            "Outputs:\n{}",
            arrow::util::pretty::pretty_format_batches(&[outputs])?
        ),
    }
    Ok(())
}
