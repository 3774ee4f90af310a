//! PNG figures of 2-D series with plotters (bitmap backend, embedded DejaVu Sans font).
//!
//! ```no_run
//! use softrod::report::{Figure, Series};
//! let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
//! Figure::new("tip x", "t (s)", "x (mm)")
//!     .with(Series::line("c = 0.1", t.iter().map(|&t| (t, t.sin())).collect()))
//!     .save_png("tip.png")
//!     .unwrap();
//! ```

use super::ReportError;
use plotters::coord::combinators::BindKeyPoints;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::Once;

/// The font family name the figures use (DejaVu Sans, embedded).
pub const FONT: &str = "sans-serif";

static FONTS: Once = Once::new();

/// Registers the embedded DejaVu Sans with plotters (idempotent, thread-safe). Called by
/// [`Figure::save_png`]; call it yourself only to draw with plotters directly.
pub fn register_fonts() {
    FONTS.call_once(|| {
        for (style, bytes) in [
            (FontStyle::Normal, dejavu::sans::regular()),
            (FontStyle::Bold, dejavu::sans::bold()),
            (FontStyle::Italic, dejavu::sans::oblique()),
            (FontStyle::Oblique, dejavu::sans::oblique()),
        ] {
            // The bytes are a valid TrueType font shipped by the crate: failure is a bug.
            plotters::style::register_font(FONT, style, bytes).unwrap_or_else(|_| panic!("DejaVu Sans did not load"));
        }
    });
}

/// Axis scale.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    Linear,
    /// Base 10; points with a non-positive coordinate on this axis are left out.
    Log,
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    Line,
    Points,
    LinePoints,
    /// A dashed line (e.g. an analytical reference).
    Dashed,
}

/// One labelled series of (x, y) points.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub mark: Mark,
    /// RGB colour; `None` picks the next colour of the palette.
    pub color: Option<(u8, u8, u8)>,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, mark: Mark) -> Self {
        Self { label: label.into(), points, mark, color: None }
    }
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, Mark::Line)
    }
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, Mark::Points)
    }
    pub fn line_points(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, Mark::LinePoints)
    }
    pub fn dashed(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, Mark::Dashed)
    }
    pub fn with_color(mut self, rgb: (u8, u8, u8)) -> Self {
        self.color = Some(rgb);
        self
    }
}

/// A figure: title, axis labels and scales, series, pixel size.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub series: Vec<Series>,
    pub size: (u32, u32),
}

/// Log-axis ticks in [lo, hi]: labelled at 1, 2, 5 x 10^k (all of 1..9 x 10^k when the range
/// spans less than a factor 10), grid lines at every 1..9 x 10^k.
fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut major, mut minor) = (Vec::new(), Vec::new());
    let narrow = hi / lo < 10.0;
    let mut p = crate::math::pow(10.0, crate::math::log10(lo).floor());
    while p <= hi {
        for m in 1..10 {
            let v = m as f64 * p;
            if v >= lo && v <= hi {
                if narrow || [1, 2, 5].contains(&m) {
                    major.push(v);
                } else {
                    minor.push(v);
                }
            }
        }
        p *= 10.0;
    }
    (major, minor)
}

/// A tick label: plain decimals in [1e-3, 1e4), scientific outside.
fn number(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(0.999e-3..1e4).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s.is_empty() || s == "-" || s == "-0" {
            "0".into()
        } else {
            s.to_string()
        }
    }
}

/// Colour-blind-safe palette (Okabe-Ito), then plotters' Palette99.
const PALETTE: [(u8, u8, u8); 7] =
    [(0, 114, 178), (213, 94, 0), (0, 158, 115), (204, 121, 167), (230, 159, 0), (86, 180, 233), (0, 0, 0)];

fn palette(i: usize) -> RGBColor {
    if i < PALETTE.len() {
        let (r, g, b) = PALETTE[i];
        RGBColor(r, g, b)
    } else {
        let c = Palette99::pick(i).to_rgba();
        RGBColor(c.0, c.1, c.2)
    }
}

impl Figure {
    /// A figure with linear axes, 1000 x 600 pixels.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series: Vec::new(),
            size: (1000, 600),
        }
    }

    /// A figure with both axes logarithmic (e.g. a convergence plot).
    pub fn log_log(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self { x_scale: Scale::Log, y_scale: Scale::Log, ..Self::new(title, x_label, y_label) }
    }

    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    pub fn with_scales(mut self, x: Scale, y: Scale) -> Self {
        self.x_scale = x;
        self.y_scale = y;
        self
    }

    pub fn with_size(mut self, w: u32, h: u32) -> Self {
        self.size = (w, h);
        self
    }

    /// The points drawn: finite, and positive on a log axis.
    fn drawn(&self, s: &Series) -> Vec<(f64, f64)> {
        let ok = |v: f64, sc: Scale| v.is_finite() && (sc == Scale::Linear || v > 0.0);
        s.points.iter().copied().filter(|&(x, y)| ok(x, self.x_scale) && ok(y, self.y_scale)).collect()
    }

    /// Data range of one axis, padded (5 % linear, a factor 1.2 logarithmic); a degenerate range is widened.
    fn range(&self, axis: usize, scale: Scale) -> Result<(f64, f64), ReportError> {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for s in &self.series {
            for p in self.drawn(s) {
                let v = if axis == 0 { p.0 } else { p.1 };
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if !lo.is_finite() {
            return Err(ReportError::new(format!("figure `{}` has no drawable point", self.title)));
        }
        Ok(match scale {
            Scale::Linear => {
                let span = if hi > lo { hi - lo } else { lo.abs().max(1e-300) };
                (lo - 0.05 * span, hi + 0.05 * span)
            }
            Scale::Log => {
                let (lo, hi) = if hi > lo { (lo, hi) } else { (lo / 2.0, hi * 2.0) };
                (lo / 1.2, hi * 1.2)
            }
        })
    }

    /// Draws the figure into a PNG file (parent directories must exist), written through a
    /// temporary beside it ([`write_png`]).
    pub fn save_png(&self, path: impl AsRef<std::path::Path>) -> Result<(), ReportError> {
        register_fonts();
        let path = path.as_ref();
        let (x0, x1) = self.range(0, self.x_scale)?;
        let (y0, y1) = self.range(1, self.y_scale)?;
        let mut rgb = vec![0u8; 3 * self.size.0 as usize * self.size.1 as usize];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, self.size).into_drawing_area();
            root.fill(&WHITE).map_err(ReportError::new)?;
            let log = |lo: f64, hi: f64| {
                let (major, minor) = log_ticks(lo, hi);
                (lo..hi).log_scale().with_key_points(major).with_light_points(minor)
            };
            match (self.x_scale, self.y_scale) {
                (Scale::Linear, Scale::Linear) => self.draw(&root, x0..x1, y0..y1),
                (Scale::Log, Scale::Linear) => self.draw(&root, log(x0, x1), y0..y1),
                (Scale::Linear, Scale::Log) => self.draw(&root, x0..x1, log(y0, y1)),
                (Scale::Log, Scale::Log) => self.draw(&root, log(x0, x1), log(y0, y1)),
            }?;
            root.present().map_err(|e| ReportError::new(format!("{}: {e}", path.display())))?;
        }
        write_png(path, &rgb, self.size)
    }

    fn draw<X, Y>(&self, root: &DrawingArea<BitMapBackend, plotters::coord::Shift>, xs: X, ys: Y) -> Result<(), ReportError>
    where
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let e = ReportError::new;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, 26))
            .margin(15)
            .x_label_area_size(55)
            .y_label_area_size(95)
            .build_cartesian_2d(xs, ys)
            .map_err(e)?;
        // A linear axis' key points carry round-off (a tick at 0 can come out as 1e-18): snap
        // values below 1e-9 of the axis span to 0.
        let (xr, yr) = (self.range(0, self.x_scale)?, self.range(1, self.y_scale)?);
        let snap = |v: f64, r: (f64, f64), sc: Scale| if sc == Scale::Linear && v.abs() < 1e-9 * (r.1 - r.0) { 0.0 } else { v };
        let xfmt = |v: &f64| number(snap(*v, xr, self.x_scale));
        let yfmt = |v: &f64| number(snap(*v, yr, self.y_scale));
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .axis_desc_style((FONT, 20))
            .label_style((FONT, 16))
            .x_label_formatter(&xfmt)
            .y_label_formatter(&yfmt)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        for (i, s) in self.series.iter().enumerate() {
            let color = s.color.map(|(r, g, b)| RGBColor(r, g, b)).unwrap_or_else(|| palette(i));
            let pts = self.drawn(s);
            let style = color.stroke_width(2);
            if s.mark == Mark::LinePoints {
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled()))).map_err(e)?;
            }
            let anno = match s.mark {
                Mark::Line | Mark::LinePoints => chart.draw_series(LineSeries::new(pts.clone(), style)).map_err(e)?,
                Mark::Dashed => chart.draw_series(DashedLineSeries::new(pts.clone(), 10, 6, style)).map_err(e)?,
                Mark::Points => chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled()))).map_err(e)?,
            };
            if !s.label.is_empty() {
                anno.label(s.label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
            }
        }
        if self.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 16))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(e)?;
        }
        Ok(())
    }
}

/// An RGB image (8 bits a channel, rows top to bottom) as PNG bytes, at zlib's best compression
/// with a filter chosen per row: the same pixels as plotters' own encoder writes, in a third to
/// a half of the bytes.
pub fn png_bytes(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, ReportError> {
    if rgb.len() != 3 * w as usize * h as usize {
        return Err(ReportError::new(format!("{} bytes for a {w} x {h} RGB image", rgb.len())));
    }
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Best);
    enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = enc.write_header().map_err(ReportError::new)?;
    writer.write_image_data(rgb).map_err(ReportError::new)?;
    writer.finish().map_err(ReportError::new)?;
    Ok(out)
}

/// Writes an RGB image as a PNG ([`png_bytes`]) through a temporary beside `path`.
pub fn write_png(path: impl AsRef<std::path::Path>, rgb: &[u8], size: (u32, u32)) -> Result<(), ReportError> {
    let path = path.as_ref();
    let bytes = png_bytes(rgb, size).map_err(|e| ReportError::new(format!("{}: {}", path.display(), e.message)))?;
    crate::io::write_bytes_via_temp(path, &bytes).map_err(ReportError::new)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The PNG holds the pixels it was given.
    #[test]
    fn png_bytes_round_trip() {
        let (w, h) = (7u32, 5u32);
        let rgb: Vec<u8> = (0..3 * w * h).map(|i| (i * 37 % 251) as u8).collect();
        let bytes = png_bytes(&rgb, (w, h)).unwrap();
        let mut r = png::Decoder::new(&bytes[..]).read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height, info.color_type), (w, h, png::ColorType::Rgb));
        assert_eq!(&buf[..info.buffer_size()], &rgb[..]);
        assert!(png_bytes(&rgb[1..], (w, h)).is_err());
    }

    /// Every scale combination renders a PNG with the embedded font (no system fonts needed).
    #[test]
    fn renders_linear_and_log_figures() {
        let dir = std::env::temp_dir().join(format!("softrod-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let pts: Vec<(f64, f64)> = (1..50).map(|i| (i as f64, 1.0 / (i as f64))).collect();
        for (k, (xs, ys)) in [(Scale::Linear, Scale::Linear), (Scale::Log, Scale::Log), (Scale::Log, Scale::Linear), (Scale::Linear, Scale::Log)]
            .into_iter()
            .enumerate()
        {
            let p = dir.join(format!("f{k}.png"));
            Figure::new("test", "x", "y")
                .with_scales(xs, ys)
                .with(Series::line("1/x", pts.clone()))
                .with(Series::points("pts", pts.clone()))
                .with(Series::dashed("ref", pts.clone()))
                .with(Series::line_points("", vec![(2.0, 0.5), (3.0, 0.25)]))
                .with_size(400, 300)
                .save_png(&p)
                .unwrap();
            let bytes = std::fs::read(&p).unwrap();
            assert_eq!(&bytes[1..4], b"PNG");
        }
        assert!(Figure::new("empty", "x", "y").save_png(dir.join("e.png")).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
