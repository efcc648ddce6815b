//! The figures of the main job's report, each with a caption naming what it draws.

use super::run::RunFigures;
use crate::plot::{
    plot_landmark_map, plot_world, Color, LegendMark, MapLayers, SeriesPlot, Style, SvgPlot, TWO_SIGMA_2D,
};
use nalgebra::Matrix2;
use sensorkit_core::geometry::{Point2, Pose2};
use sensorkit_core::map::LandmarkKind;
use sensorkit_core::uncertainty::chi2_quantile;
use sensorkit_sim::LandmarkKind as WorldLandmark;

const TRUTH: Color = Color::BLACK;
const DR: Color = Color::ORANGE;
const EST: Color = Color::GREEN;

/// "a, b and c".
fn list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

/// The trajectories: truth on top (thin black), the estimate under it (wide translucent green),
/// dead reckoning (solid orange) with its 2σ ellipses (thin, lighter).
pub(super) fn trajectory_plot(f: &RunFigures) -> Option<(SvgPlot, String)> {
    if f.dead_reckoning.is_none() && f.estimate.is_none() {
        return None;
    }
    let mut plot = SvgPlot::new(1100.0, 700.0);
    plot.set_title("Where the robot went, and where each method thinks it went");
    if let Some(w) = f.world {
        plot_world(&mut plot, w);
    } else if !f.laser_points.is_empty() {
        // Without a world, the laser points placed with the estimate show the building.
        plot.set_autofit(false)
            .add_points(f.laser_points, 0.6, Style::fill(Color::rgb(190, 190, 190)))
            .set_autofit(true);
    }
    let mut drawn = Vec::new();
    if let Some(dr) = f.dead_reckoning {
        let every = (dr.len() / 15).max(1);
        let ellipses = Style::stroke(DR).with_width(0.8).with_opacity(0.55).dashed();
        plot.add_trajectory_styled(dr, every, TWO_SIGMA_2D, Style::stroke(DR).with_width(1.5), ellipses)
            .add_legend_entry("dead reckoning", Style::stroke(DR).with_width(1.5), LegendMark::Line)
            .add_legend_entry("dead reckoning 2σ", ellipses, LegendMark::Ellipse);
        drawn.push("dead reckoning (orange) with its 2σ ellipses (dashed), which grow without bound".to_string());
    }
    if let Some((est, name)) = &f.estimate {
        let every = (est.len() / 15).max(1);
        let ellipses = Style::stroke(EST).with_width(0.9);
        plot.add_trajectory_styled(
            est,
            every,
            TWO_SIGMA_2D,
            Style::stroke(EST).with_width(4.0).with_opacity(0.5),
            ellipses,
        )
        .add_legend_entry(name, Style::stroke(EST).with_width(4.0).with_opacity(0.5), LegendMark::Line)
        .add_legend_entry(&format!("{name} 2σ"), ellipses, LegendMark::Ellipse);
        drawn.push(format!("the {name} estimate (wide green) with its 2σ ellipses"));
    }
    if let Some(t) = f.truth {
        let poses: Vec<Pose2> = t.points.iter().map(|p| p.pose).collect();
        plot.add_path(&poses, Style::stroke(TRUTH).with_width(1.2)).add_legend_entry(
            "truth",
            Style::stroke(TRUTH).with_width(1.2),
            LegendMark::Line,
        );
        drawn.insert(0, "the true path (thin black, on top)".to_string());
    }
    let start = f.truth.or(f.dead_reckoning).and_then(|t| t.points.first()).map(|p| p.pose);
    if let Some(s) = start {
        plot.add_pose(&s, 0.6, Style::stroke(Color::PURPLE).with_width(2.0)).add_legend_entry(
            "start",
            Style::fill(Color::PURPLE),
            LegendMark::Dot,
        );
    }
    let look = if f.truth.is_some() && f.estimate.is_some() {
        " Where the green band hides the black line, the estimate is right; the dead-reckoned path drifts away."
    } else {
        ""
    };
    let clipped = " Ellipses larger than the frame are clipped.";
    Some((plot, format!("{}.{look}{clipped}", capitalize(&list(&drawn)))))
}

fn capitalize(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or_else(String::new, |first| first.to_uppercase().collect::<String>() + c.as_str())
}

/// The estimated map over the true world (or the laser points).
pub(super) fn map_plot(f: &RunFigures) -> Option<(SvgPlot, String)> {
    let map = f.map?;
    let mut plot = SvgPlot::new(1100.0, 700.0);
    plot.set_title("The map: estimated walls and corners with 2σ ellipses");
    let mut drawn = Vec::new();
    if let Some(w) = f.world {
        plot_world(&mut plot, w);
        plot.add_legend_entry("true walls", Style::stroke(Color::rgb(64, 64, 64)).with_width(2.0), LegendMark::Line);
        if w.landmarks.iter().any(|l| l.kind == WorldLandmark::Corner) {
            plot.add_legend_entry("true corners", Style::fill(Color::BLACK), LegendMark::Dot);
            drawn.push("the true world (dark grey walls, black corners)".to_string());
        } else {
            drawn.push("the true world (dark grey walls)".to_string());
        }
    }
    plot.set_autofit(f.world.is_none());
    // The laser points give the walls their extent; over a true world they are not drawn.
    let layers = MapLayers { laser_points: f.laser_points, trajectory: None, dead_reckoning: None };
    if f.world.is_some() {
        let mut hidden = SvgPlot::new(100.0, 100.0);
        plot_landmark_map(&mut hidden, map, &layers, 0.1);
        plot.merge_from(&hidden, usize::from(!f.laser_points.is_empty()));
    } else {
        plot_landmark_map(&mut plot, map, &layers, 0.1);
    }
    plot.set_autofit(true);
    let lines = map.of_kind(LandmarkKind::Line).count();
    let points = map.landmarks().len() - lines;
    if f.world.is_none() && !f.laser_points.is_empty() {
        drawn.push("the laser points placed with the estimate (light grey)".to_string());
    }
    drawn.push(format!("{lines} estimated walls (blue, drawn where laser points support them)"));
    drawn.push(format!("{points} estimated corners and points (red dots with 2σ ellipses)"));
    Some((
        plot,
        format!(
            "{}. Estimated walls should lie on the true ones, and each true corner inside an ellipse.",
            capitalize(&list(&drawn))
        ),
    ))
}

/// One scan, a small figure per method.
pub(super) fn scan_plots(f: &RunFigures) -> Option<(Vec<String>, String)> {
    let scan = f.scan.as_ref()?;
    let svgs = scan
        .methods
        .iter()
        .enumerate()
        .map(|(i, (name, segments))| {
            let mut p = SvgPlot::new(380.0, 330.0);
            p.set_title(&format!("{name}: {} segments", segments.len()))
                .add_points(&scan.points, 1.2, Style::fill(Color::GREY))
                .add_segments(segments, Style::stroke(Color::palette(i + 3)).with_width(2.5))
                .add_pose(&Pose2::identity(), 0.4, Style::stroke(Color::BLACK).with_width(1.5));
            p.to_svg()
        })
        .collect();
    let names: Vec<String> = scan.methods.iter().map(|m| m.0.clone()).collect();
    Some((
        svgs,
        format!(
            "The scan at t = {:.1} s in the laser frame (grey points, the laser at the origin facing +x) and the segments of {}. \
             Compare where each method splits a wall and which clutter it mistakes for one.",
            scan.t,
            list(&names)
        ),
    ))
}

/// The 95% band of a χ² variable with `dof` degrees of freedom.
fn band(dof: f64) -> Option<(f64, f64)> {
    Some((chi2_quantile(0.025, dof).ok()?, chi2_quantile(0.975, dof).ok()?))
}

/// NEES over time against the χ²₃ 95% band.
pub(super) fn nees_plot(f: &RunFigures) -> Option<(String, String)> {
    if f.nees.is_empty() {
        return None;
    }
    let (lo, hi) = band(3.0)?;
    let inside = f.nees.iter().filter(|p| p.1 >= lo && p.1 <= hi).count() as f64 / f.nees.len() as f64;
    let mut p = SeriesPlot::new(1100.0, 320.0, "time (s)", "NEES (log scale)");
    let shade = Style::fill(Color::rgb(200, 230, 200)).with_opacity(0.8);
    let mut sorted: Vec<f64> = f.nees.iter().map(|p| p.1).filter(|v| v.is_finite()).collect();
    sorted.sort_by(f64::total_cmp);
    let p99 = sorted.get(sorted.len().saturating_sub(1) * 99 / 100).copied().unwrap_or(hi);
    p.set_title("NEES of the robot pose against the truth")
        .set_log_y(true)
        .set_y_range(0.01, (10.0 * hi).max(2.0 * p99))
        .add_band(lo, hi, shade)
        .add_line(&f.nees, Style::stroke(Color::BLUE).with_width(1.2))
        .add_legend_entry("NEES (x, y, θ)", Style::stroke(Color::BLUE).with_width(1.2), LegendMark::Line)
        .add_legend_entry("95% band of χ²₃", shade, LegendMark::Patch);
    Some((
        p.to_svg(),
        format!(
            "The normalized estimation error squared (e Pˉ¹ e) at each pose, and the band [{lo:.2}, {hi:.2}] that a consistent \
             filter's NEES stays in 95% of the time: here {:.0}% of the poses. Above the band the filter is overconfident; \
             values beyond the frame are clipped.",
            100.0 * inside
        ),
    ))
}

/// NIS per degree of freedom of each update, against the band of its most common size.
pub(super) fn nis_plot(f: &RunFigures) -> Option<(String, String)> {
    let used: Vec<&(f64, f64, usize)> = f.nis.iter().filter(|n| n.2 > 0 && n.1.is_finite()).collect();
    if used.is_empty() {
        return None;
    }
    let mut dofs: Vec<usize> = used.iter().map(|n| n.2).collect();
    dofs.sort_unstable();
    let d = dofs[dofs.len() / 2];
    let (lo, hi) = band(d as f64)?;
    let points: Vec<(f64, f64)> = used.iter().map(|n| (n.0, n.1 / n.2 as f64)).collect();
    let mean = points.iter().map(|p| p.1).sum::<f64>() / points.len() as f64;
    let shade = Style::fill(Color::rgb(200, 215, 240)).with_opacity(0.8);
    let mut p = SeriesPlot::new(1100.0, 320.0, "time (s)", "NIS / degrees of freedom (log scale)");
    p.set_title("NIS of each update")
        .set_log_y(true)
        .add_band(lo / d as f64, hi / d as f64, shade)
        .add_dots(&points, 1.6, Style::fill(Color::PURPLE))
        .add_legend_entry("NIS / dof per update", Style::fill(Color::PURPLE), LegendMark::Dot)
        .add_legend_entry(&format!("95% band, dof = {d}"), shade, LegendMark::Patch);
    Some((
        p.to_svg(),
        format!(
            "The normalized innovation squared of each batch update divided by its degrees of freedom (mean {mean:.2}; 1 for a \
             consistent filter), with the 95% band of χ²_d/d for the median batch size d = {d}. It needs no ground truth."
        ),
    ))
}

/// Sampled end poses against the linearized 95% ellipse.
pub(super) fn banana_plot(f: &RunFigures) -> Option<(SvgPlot, String)> {
    let b = f.banana.as_ref()?;
    let mut plot = SvgPlot::new(1100.0, 600.0);
    plot.set_title("Sampled poses against the linearized ellipse");
    let pts: Vec<Point2> = b.samples.iter().map(|p| Point2::new(p.x, p.y)).collect();
    let c = &b.linearized.cov;
    let xy = Matrix2::new(c[(0, 0)], c[(0, 1)], c[(1, 0)], c[(1, 1)]);
    let mean = Point2::new(b.linearized.mean.x, b.linearized.mean.y);
    plot.add_points(&pts, 1.0, Style::fill(Color::BLUE).with_opacity(0.35));
    plot.add_covariance_ellipse(mean, &xy, 0.95, Style::stroke(Color::RED).with_width(2.0)).ok()?;
    plot.add_points(&[mean], 3.0, Style::fill(Color::RED))
        .add_legend_entry("sampled end poses", Style::fill(Color::BLUE), LegendMark::Dot)
        .add_legend_entry("linearized 95% ellipse", Style::stroke(Color::RED).with_width(2.0), LegendMark::Ellipse)
        .add_legend_entry("linearized end pose", Style::fill(Color::RED), LegendMark::Dot);
    Some((
        plot,
        format!(
            "{} end poses of {}, each increment drawn from its noise model and composed exactly, and the first-order 95% ellipse: \
             {:.1}% of the samples fall inside it (95% if the linearization were exact). The frame shows the end of the stretch, \
             {:.1} m from its start. A curved cloud (a banana) is the heading uncertainty swinging the position; the ellipse \
             cannot bend.",
            b.samples.len(),
            b.description,
            100.0 * b.fraction_inside,
            b.linearized.mean.x.hypot(b.linearized.mean.y)
        ),
    ))
}
