//! `magswim plot`: a colour map of one column of a sweep's results over two others.
use crate::plot::{maximum, read_map, short, write_map};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Results CSV of `magswim sweep` or `magswim merge`.
    pub results: PathBuf,
    /// Column on the horizontal axis (a result field such as mn, or a swept input).
    #[arg(long)]
    pub x: String,
    /// Column on the vertical axis.
    #[arg(long)]
    pub y: String,
    /// Column that colours the cells.
    #[arg(long, default_value = "blpc")]
    pub z: String,
    /// Output prefix: writes PREFIX.png and PREFIX.svg (default: next to the CSV, named by z_x_y).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: &PlotArgs) -> Result<()> {
    let data = read_map(&args.results, &args.x, &args.y, &args.z)?;
    let prefix = args.out.clone().unwrap_or_else(|| {
        args.results
            .with_file_name(format!("{}_{}_{}", args.z, args.x, args.y))
    });
    let (png, svg) = write_map(&data, &prefix)?;
    match maximum(&data) {
        Some(b) => println!(
            "{}, {}: max {} = {} at {} = {}, {} = {}",
            png.display(),
            svg.display(),
            args.z,
            short(b.2),
            args.x,
            short(b.0),
            args.y,
            short(b.1)
        ),
        None => println!("{}, {}: no finite {}", png.display(), svg.display(), args.z),
    }
    Ok(())
}
