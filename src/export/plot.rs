//! The trade-off plot of a psi sweep (`wangfab sweep`): mean error against pieces and against
//! tile types, the curve a maker picks a tiling from.

use std::path::Path;

use image::RgbImage;
use plotters::prelude::*;

use super::Staged;
use crate::Error;

/// One tiling of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    pub psi: f64,
    pub pieces: usize,
    pub types: usize,
    pub mean_error: f64,
}

const SIZE: (u32, u32) = (1200, 500);

fn draw(points: &[SweepPoint], buf: &mut [u8]) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::with_buffer(buf, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(SIZE.0 / 2);
    let max_err = points.iter().map(|p| p.mean_error * 100.0).fold(0.0, f64::max) * 1.1 + 0.1;
    let x_of_pieces: fn(&SweepPoint) -> usize = |p| p.pieces;
    let x_of_types: fn(&SweepPoint) -> usize = |p| p.types;
    let panels = [(&left, "pieces", x_of_pieces), (&right, "tile types", x_of_types)];
    for (area, label, x_of) in panels {
        let max_x = points.iter().map(x_of).max().unwrap_or(1) as f64 * 1.05 + 1.0;
        let min_x = points.iter().map(x_of).min().unwrap_or(0) as f64 * 0.95;
        let mut chart = ChartBuilder::on(area)
            .caption(format!("mean error vs {label}"), ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(min_x..max_x, 0.0..max_err)?;
        chart.configure_mesh().x_desc(label).y_desc("mean error (%)").label_style(("sans-serif", 15)).draw()?;
        let mut pts: Vec<(f64, f64)> = points.iter().map(|p| (x_of(p) as f64, p.mean_error * 100.0)).collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart.draw_series(LineSeries::new(pts.clone(), BLUE.stroke_width(2)))?;
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, BLUE.filled())))?;
    }
    root.present()?;
    Ok(())
}

/// Writes the two-panel plot as a PNG.
pub fn write_sweep_plot(points: &[SweepPoint], dest: &Path, staged: &mut Staged) -> Result<(), Error> {
    write_plot(dest, staged, SIZE, |buf| draw(points, buf))
}

/// The Pareto front of one type budget: (pieces, error) of the tilings no other tiling of the
/// budget beats in both.
#[derive(Clone, Debug, PartialEq)]
pub struct ParetoCurve {
    /// The type budget (`None`: no budget).
    pub types: Option<usize>,
    pub points: Vec<(usize, f64)>,
}

const PARETO_SIZE: (u32, u32) = (800, 500);

fn draw_pareto(curves: &[ParetoCurve], label: &str, buf: &mut [u8]) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::with_buffer(buf, PARETO_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let all = || curves.iter().flat_map(|c| c.points.iter());
    let max_err = all().map(|p| p.1 * 100.0).fold(0.0, f64::max) * 1.1 + 0.1;
    let max_x = all().map(|p| p.0).max().unwrap_or(1) as f64 * 1.05 + 1.0;
    let min_x = all().map(|p| p.0).min().unwrap_or(0) as f64 * 0.95;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{label} vs pieces, per type budget"), ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(min_x..max_x, 0.0..max_err)?;
    chart.configure_mesh().x_desc("pieces").y_desc(format!("{label} (%)")).label_style(("sans-serif", 15)).draw()?;
    for (i, c) in curves.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        let pts: Vec<(f64, f64)> = c.points.iter().map(|&(p, e)| (p as f64, e * 100.0)).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))?
            .label(c.types.map_or("no type budget".into(), |t| format!("{t} types")))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE)
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()?;
    root.present()?;
    Ok(())
}

/// Writes the Pareto fronts of a (types, pieces) sweep as a PNG; `label` names the error.
pub fn write_pareto_plot(curves: &[ParetoCurve], label: &str, dest: &Path, staged: &mut Staged) -> Result<(), Error> {
    write_plot(dest, staged, PARETO_SIZE, |buf| draw_pareto(curves, label, buf))
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

fn write_plot(
    dest: &Path,
    staged: &mut Staged,
    size: (u32, u32),
    draw: impl FnOnce(&mut [u8]) -> DrawResult,
) -> Result<(), Error> {
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        // The font is compiled in; registering it cannot fail on valid bytes.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    draw(&mut buf).map_err(|e| Error::Output { path: dest.to_path_buf(), why: e.to_string() })?;
    let img = RgbImage::from_raw(size.0, size.1, buf).expect("buffer of the plot's size");
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(|e| Error::Output { path: dest.to_path_buf(), why: e.to_string() })?;
    staged.write(dest, &bytes)
}
