//! The four panels of the paper's Fig. 3: force, control effort, K_sp_hat against K_sp, and
//! tracking error, drawn from the run's [`Envelope`] (min/max bands per time bucket).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::error::{HarnessError, Result};
use crate::observe::Envelope;

/// Signal positions in the envelope, as recorded by the run.
#[derive(Debug, Clone, Copy)]
pub struct FigureSignals {
    pub force: usize,
    pub control: usize,
    pub stiffness: usize,
    pub stiffness_estimate: usize,
    pub error: usize,
}

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The font is compiled in, so figures look the same on every machine.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

fn range_of(series: &[&[(f64, f64, f64, f64)]]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in series {
        for &(_, a, b, _) in s.iter() {
            if a.is_finite() && b.is_finite() {
                lo = lo.min(a);
                hi = hi.max(b);
            }
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05)
        .max(hi.abs().max(lo.abs()) * 1e-6)
        .max(1e-12);
    (lo - pad, hi + pad)
}

fn draw_error<E: std::fmt::Debug>(path: &Path) -> impl Fn(E) -> HarnessError + '_ {
    move |e| HarnessError::Figure {
        path: path.to_path_buf(),
        message: format!("{e:?}"),
    }
}

/// Write the figure as a PNG.
pub fn write_figure(
    path: &Path,
    title: &str,
    envelope: &Envelope,
    s: FigureSignals,
    desired: (f64, f64),
) -> Result<()> {
    register_font();
    let err = draw_error(path);
    let root = BitMapBackend::new(path, (1600, 1200)).into_drawing_area();
    root.fill(&WHITE).map_err(&err)?;
    let (title_area, body) = root.split_vertically(50);
    title_area.titled(title, ("sans-serif", 26)).map_err(&err)?;
    let panels = body.split_evenly((2, 2));
    let t_end = envelope.start_s + envelope.bucket_s * envelope.bucket_count() as f64;
    let x_range = envelope.start_s..t_end.max(envelope.start_s + 1e-9);

    let force = envelope.series(s.force);
    let control = envelope.series(s.control);
    let stiffness = envelope.series(s.stiffness);
    let estimate = envelope.series(s.stiffness_estimate);
    let error = envelope.series(s.error);

    let band = |area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
                caption: &str,
                y_label: &str,
                data: &[(f64, f64, f64, f64)],
                color: RGBColor,
                guides: &[(f64, &str)]|
     -> Result<()> {
        let mut lo_hi = range_of(&[data]);
        for (g, _) in guides {
            lo_hi.0 = lo_hi.0.min(*g);
            lo_hi.1 = lo_hi.1.max(*g);
        }
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range.clone(), lo_hi.0..lo_hi.1)
            .map_err(&err)?;
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .y_desc(y_label)
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(&err)?;
        chart
            .draw_series(data.iter().map(|&(t, lo, hi, _)| {
                PathElement::new(vec![(t, lo), (t, hi)], color.stroke_width(2))
            }))
            .map_err(&err)?;
        for (value, label) in guides {
            chart
                .draw_series(LineSeries::new(
                    [(x_range.start, *value), (x_range.end, *value)],
                    BLACK.mix(0.6).stroke_width(1),
                ))
                .map_err(&err)?
                .label(*label);
        }
        Ok(())
    };

    let (peak, valley) = desired;
    let tol = 0.02 * (peak - valley);
    band(
        &panels[0],
        "(a) force y [N]",
        "N",
        &force,
        RGBColor(31, 119, 180),
        &[(peak, "desired peak"), (valley, "desired valley")],
    )?;
    band(
        &panels[1],
        "(b) control effort u [V]",
        "V",
        &control,
        RGBColor(214, 39, 40),
        &[],
    )?;

    // (c) K_sp_hat against K_sp: bucket means as lines.
    let (lo, hi) = range_of(&[&stiffness, &estimate]);
    let mut chart = ChartBuilder::on(&panels[2])
        .caption("(c) specimen stiffness [N/m]", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range.clone(), lo..hi)
        .map_err(&err)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc("N/m")
        .y_label_formatter(&|v| format!("{v:.2e}"))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(&err)?;
    chart
        .draw_series(LineSeries::new(
            stiffness.iter().map(|p| (p.0, p.3)),
            BLACK.stroke_width(3),
        ))
        .map_err(&err)?
        .label("K_sp (true)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
    chart
        .draw_series(LineSeries::new(
            estimate.iter().map(|p| (p.0, p.3)),
            RGBColor(44, 160, 44).stroke_width(2),
        ))
        .map_err(&err)?
        .label("K_sp_hat (used by the law)")
        .legend(|(x, y)| {
            PathElement::new(
                vec![(x, y), (x + 20, y)],
                RGBColor(44, 160, 44).stroke_width(2),
            )
        });
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()
        .map_err(&err)?;

    band(
        &panels[3],
        "(d) tracking error e0 = y_ref - y [N]",
        "N",
        &error,
        RGBColor(148, 103, 189),
        &[(tol, "2 % of range"), (-tol, "")],
    )?;
    root.present().map_err(&err)?;
    Ok(())
}
