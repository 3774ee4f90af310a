//! `softrod animate`: a recording drawn as the rod in three orthographic views (front x-z, side
//! y-z, top x-y), as an animated GIF or one frame as a PNG.
//!
//! Each element is drawn as a shaded capsule of its current radius with its cross-section ring
//! (the circle spanned by d1 and d2) and a d1 tick (so twist shows), far elements first (painter's
//! order along each view's line of sight). The target is a red ring with a cross, the actuator
//! forces are arrows along the last element's d3 from where each chamber sits (lever arm times
//! radius, at its angle in the thesis frame (-d2, d1)), their length proportional to the force
//! (the clamp force is 60 % of the rod length). One scale for all three views and all frames.
//! The GIF uses a fixed palette (a 6x6x6 cube and 39 greys, the last index transparent):
//! deterministic and fast. Each frame after the first holds only the rectangle that changed, its
//! unchanged pixels transparent over the previous frame (kept: disposal `Keep`), which makes the
//! file several times smaller and shows the same pictures.

use super::VisualError;
use crate::recording::{Frame, ObstacleKind, ObstacleSample, Recording};
use crate::report::plot::{register_fonts, FONT};
use crate::vec3::{add, scale, V3};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// How to draw an animation.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimateOptions {
    /// Image width in pixels (the height follows: a header line and three square views).
    pub width: u32,
    /// Most frames in the GIF: longer recordings are subsampled evenly (the last frame always kept).
    pub max_frames: usize,
    /// Playback speed relative to simulated time.
    pub speed: f64,
}

impl Default for AnimateOptions {
    fn default() -> Self {
        Self { width: 960, max_frames: 150, speed: 1.0 }
    }
}

impl AnimateOptions {
    fn validate(&self) -> Result<(), VisualError> {
        if !(240..=4096).contains(&self.width) {
            return Err(VisualError::option("--width", self.width, "240..=4096 pixels"));
        }
        if self.max_frames == 0 || self.max_frames > 10_000 {
            return Err(VisualError::option("--max-frames", self.max_frames, "1..=10000"));
        }
        if !(self.speed.is_finite() && self.speed > 0.0 && self.speed <= 1000.0) {
            return Err(VisualError::option("--speed", self.speed, "a number in (0, 1000]"));
        }
        Ok(())
    }

    fn size(&self) -> (u32, u32) {
        let w = self.width - self.width % 3;
        (w, w / 3 + HEADER)
    }
}

const HEADER: u32 = 48;
/// Arrow length at the clamp force, as a fraction of the rod length.
const ARROW_AT_MAX: f64 = 0.6;
const ACTUATOR_COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(127, 127, 127),
];

/// A view: the two screen axes (right, up) and the line of sight (depth grows away from the eye).
struct View {
    name: &'static str,
    u: usize,
    v: usize,
    depth: fn(V3) -> f64,
}

const VIEWS: [View; 3] = [
    View { name: "front (x right, z up)", u: 0, v: 2, depth: |p| p[1] },
    View { name: "side (y right, z up)", u: 1, v: 2, depth: |p| -p[0] },
    View { name: "top (x right, y up)", u: 0, v: 1, depth: |p| -p[2] },
];

/// The chambers' points at the tip and their arrow ends (m).
fn arrows(rec: &Recording, f: &Frame) -> Vec<(V3, V3)> {
    let h = &rec.header;
    let n = h.n_elements;
    let (q, r, tip) = (f.rod.directors[n - 1], f.rod.radii[n - 1], f.tip());
    let (d1, d2, d3) = ([q[0], q[1], q[2]], [q[3], q[4], q[5]], [q[6], q[7], q[8]]);
    h.actuators
        .iter()
        .zip(&f.rod.forces)
        .map(|(&[c, s], &force)| {
            // Thesis frame: D1 = -d2, D2 = d1.
            let at = add(tip, scale(add(scale(d2, -c), scale(d1, s)), h.lever_arm * r));
            let end = add(at, scale(d3, ARROW_AT_MAX * h.length * force / h.max_force));
            (at, end)
        })
        .collect()
}

/// Screen mapping shared by every frame: one scale (pixels per metre) and each view's centre.
struct Layout {
    scale: f64,
    centres: [(f64, f64); 3],
    panel: f64,
}

impl Layout {
    fn new(rec: &Recording, panel: f64) -> Result<Self, VisualError> {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut eat = |p: V3, pad: f64| {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i] - pad);
                hi[i] = hi[i].max(p[i] + pad);
            }
        };
        for f in &rec.frames {
            let rmax = f.rod.radii.iter().cloned().fold(0.0, f64::max);
            for p in &f.rod.positions {
                eat(*p, rmax);
            }
            if let Some(t) = f.target {
                eat(t, 0.0);
            }
            for (a, b) in arrows(rec, f) {
                eat(a, 0.0);
                eat(b, 0.0);
            }
            // Spheres and cylinders are in view; a wall is drawn where it crosses the view.
            for o in &f.obstacles {
                match o.kind {
                    ObstacleKind::Sphere => eat(o.center, o.radius),
                    ObstacleKind::Cylinder => {
                        eat(add(o.center, scale(o.axis, 0.5 * o.length)), o.radius);
                        eat(add(o.center, scale(o.axis, -0.5 * o.length)), o.radius);
                    }
                    ObstacleKind::Plane => {}
                }
            }
        }
        if !(lo.iter().chain(&hi).all(|x| x.is_finite())) {
            return Err(VisualError::new("the recording's positions are not finite"));
        }
        let margin = 0.12 * panel;
        let mut s = f64::INFINITY;
        let mut centres = [(0.0, 0.0); 3];
        for (c, view) in centres.iter_mut().zip(&VIEWS) {
            let (du, dv) = (hi[view.u] - lo[view.u], hi[view.v] - lo[view.v]);
            s = s.min((panel - 2.0 * margin) / du.max(1e-9)).min((panel - 2.0 * margin) / dv.max(1e-9));
            *c = (0.5 * (lo[view.u] + hi[view.u]), 0.5 * (lo[view.v] + hi[view.v]));
        }
        Ok(Self { scale: s, centres, panel })
    }

    /// Pixel of `p` in view `k`.
    fn px(&self, k: usize, p: V3) -> (f64, f64) {
        let view = &VIEWS[k];
        let (cu, cv) = self.centres[k];
        let x = self.panel * (k as f64 + 0.5) + (p[view.u] - cu) * self.scale;
        let y = HEADER as f64 + 0.5 * self.panel - (p[view.v] - cv) * self.scale;
        (x, y)
    }
}

fn ip((x, y): (f64, f64)) -> (i32, i32) {
    (x.round() as i32, y.round() as i32)
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Draws frame `i` of `rec` onto `root`.
fn draw_frame(root: &Area, rec: &Recording, layout: &Layout, i: usize) -> Result<(), VisualError> {
    let e = VisualError::draw;
    let f = &rec.frames[i];
    let n = rec.header.n_elements;
    root.fill(&WHITE).map_err(e)?;
    let font = |size: f64| (FONT, size).into_font();
    // Header: time, tip error (or tip), forces.
    let status = match (f.tip_error, f.target) {
        (Some(err), Some(_)) => format!("t = {:.3} s    tip error = {:.4} mm", f.rod.time, err * 1e3),
        _ => {
            let t = f.tip();
            format!("t = {:.3} s    tip = [{:.2}, {:.2}, {:.2}] mm", f.rod.time, t[0] * 1e3, t[1] * 1e3, t[2] * 1e3)
        }
    };
    root.draw(&Text::new(status, (10, 8), font(18.0).color(&BLACK))).map_err(e)?;
    let mut x = 10;
    for (k, force) in f.rod.forces.iter().enumerate() {
        let s = format!("F{} = {:.4} N", k + 1, force);
        root.draw(&Text::new(s.clone(), (x, 30), font(13.0).color(&ACTUATOR_COLOURS[k % 8]))).map_err(e)?;
        x += 14 + 7 * s.len() as i32;
    }
    let arrows = arrows(rec, f);
    let panel = layout.panel;
    for (k, view) in VIEWS.iter().enumerate() {
        let x0 = (panel * k as f64) as i32;
        let (x1, y0, y1) = ((panel * (k + 1) as f64) as i32 - 1, HEADER as i32, (HEADER as f64 + panel) as i32 - 1);
        root.draw(&Rectangle::new([(x0 + 2, y0 + 2), (x1 - 2, y1 - 2)], RGBColor(200, 200, 200).stroke_width(1))).map_err(e)?;
        root.draw(&Text::new(view.name, (x0 + 8, y0 + 6), font(13.0).color(&RGBColor(90, 90, 90)))).map_err(e)?;
        // Scale bar: 1 cm.
        let bar = 0.01 * layout.scale;
        let (bx, by) = (x0 + 10, y1 - 14);
        root.draw(&PathElement::new(vec![(bx, by), (bx + bar.round() as i32, by)], BLACK.stroke_width(2))).map_err(e)?;
        root.draw(&Text::new("1 cm", (bx + bar.round() as i32 + 6, by - 7), font(12.0).color(&BLACK))).map_err(e)?;
        // The clamped base.
        let base = ip(layout.px(k, f.rod.positions[0]));
        let r0 = (f.rod.radii[0] * layout.scale * 1.6).max(4.0) as i32;
        root.draw(&Rectangle::new([(base.0 - r0, base.1 - 2), (base.0 + r0, base.1 + 2)], RGBColor(60, 60, 60).filled())).map_err(e)?;
        // Obstacles, behind the rod: grey (red when vulnerable), darker while touched, with the
        // force the rod puts on each as an arrow from its centre (the actuator arrows' scale).
        for o in &f.obstacles {
            draw_obstacle(root, layout, k, o, panel, x0, x1, y0, y1, rec)?;
        }
        // Elements, far first.
        let mut order: Vec<usize> = (0..n).collect();
        let depth = |j: usize| (view.depth)(scale(add(f.rod.positions[j], f.rod.positions[j + 1]), 0.5));
        order.sort_by(|&a, &b| depth(b).total_cmp(&depth(a)));
        for &j in &order {
            let (a, b) = (layout.px(k, f.rod.positions[j]), layout.px(k, f.rod.positions[j + 1]));
            let r = f.rod.radii[j] * layout.scale;
            // Shade by height along the rod: base darker, tip lighter.
            let shade = 0.55 + 0.45 * (j as f64 / n.max(1) as f64);
            let fill = RGBColor((70.0 * shade) as u8, (150.0 * shade) as u8, (160.0 * shade + 40.0) as u8);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len = (dx * dx + dy * dy).sqrt();
            root.draw(&Circle::new(ip(a), r.round() as i32, fill.filled())).map_err(e)?;
            root.draw(&Circle::new(ip(b), r.round() as i32, fill.filled())).map_err(e)?;
            if len > 1e-9 {
                let (nx, ny) = (-dy / len * r, dx / len * r);
                let quad = vec![ip((a.0 + nx, a.1 + ny)), ip((b.0 + nx, b.1 + ny)), ip((b.0 - nx, b.1 - ny)), ip((a.0 - nx, a.1 - ny))];
                root.draw(&Polygon::new(quad, fill.filled())).map_err(e)?;
            }
        }
        // Cross-section rings (the half facing the eye) and d1 ticks, over the tube, far first.
        for &j in &order {
            let q = f.rod.directors[j];
            let (d1, d2) = ([q[0], q[1], q[2]], [q[3], q[4], q[5]]);
            let c = scale(add(f.rod.positions[j], f.rod.positions[j + 1]), 0.5);
            let r = f.rod.radii[j];
            let at = |th: f64| add(scale(d1, crate::math::cos(th)), scale(d2, crate::math::sin(th)));
            let mut arc: Vec<(i32, i32)> = Vec::new();
            for s in 0..=32 {
                let th = s as f64 * std::f64::consts::TAU / 32.0;
                let o = at(th);
                if (view.depth)(add(c, o)) <= (view.depth)(c) + 1e-12 {
                    arc.push(ip(layout.px(k, add(c, scale(o, r)))));
                } else if arc.len() > 1 {
                    root.draw(&PathElement::new(std::mem::take(&mut arc), RGBColor(25, 70, 85).stroke_width(1))).map_err(e)?;
                } else {
                    arc.clear();
                }
            }
            if arc.len() > 1 {
                root.draw(&PathElement::new(arc, RGBColor(25, 70, 85).stroke_width(1))).map_err(e)?;
            }
            if (view.depth)(add(c, d1)) <= (view.depth)(c) + 1e-12 {
                let tick = vec![ip(layout.px(k, add(c, scale(d1, 0.6 * r)))), ip(layout.px(k, add(c, scale(d1, r))))];
                root.draw(&PathElement::new(tick, RGBColor(235, 120, 20).stroke_width(2))).map_err(e)?;
            }
        }
        // Actuator forces.
        for (a, (from, to)) in arrows.iter().enumerate() {
            let (p, q) = (layout.px(k, *from), layout.px(k, *to));
            let colour = ACTUATOR_COLOURS[a % 8];
            let (dx, dy) = (q.0 - p.0, q.1 - p.1);
            let len = (dx * dx + dy * dy).sqrt();
            root.draw(&Circle::new(ip(p), 2, colour.filled())).map_err(e)?;
            if len < 2.0 {
                continue;
            }
            root.draw(&PathElement::new(vec![ip(p), ip(q)], colour.stroke_width(2))).map_err(e)?;
            let (ux, uy) = (dx / len, dy / len);
            let head = 7.0_f64.min(0.5 * len);
            for side in [-1.0, 1.0] {
                let w = (q.0 - head * ux + side * 0.5 * head * uy, q.1 - head * uy - side * 0.5 * head * ux);
                root.draw(&PathElement::new(vec![ip(q), ip(w)], colour.stroke_width(2))).map_err(e)?;
            }
        }
        // Target and tip.
        if let Some(t) = f.target {
            let c = ip(layout.px(k, t));
            let red = RGBColor(220, 30, 30);
            root.draw(&Circle::new(c, 6, red.stroke_width(2))).map_err(e)?;
            root.draw(&PathElement::new(vec![(c.0 - 9, c.1), (c.0 + 9, c.1)], red.stroke_width(1))).map_err(e)?;
            root.draw(&PathElement::new(vec![(c.0, c.1 - 9), (c.0, c.1 + 9)], red.stroke_width(1))).map_err(e)?;
        }
        root.draw(&Circle::new(ip(layout.px(k, f.tip())), 3, BLACK.filled())).map_err(e)?;
    }
    Ok(())
}

/// One obstacle in view `k`: a sphere as a disc, a cylinder as the capsule of its axis, a wall as
/// the line where it crosses the view plane through its origin (nothing when it faces the view);
/// the force on it as an arrow from where it is touched.
#[allow(clippy::too_many_arguments)]
fn draw_obstacle(root: &Area, layout: &Layout, k: usize, o: &ObstacleSample, panel: f64, x0: i32, x1: i32, y0: i32, y1: i32, rec: &Recording) -> Result<(), VisualError> {
    let e = VisualError::draw;
    let view = &VIEWS[k];
    let fill = match (o.vulnerable, o.touching) {
        (true, true) => RGBColor(200, 60, 60),
        (true, false) => RGBColor(235, 150, 150),
        (false, true) => RGBColor(120, 120, 120),
        (false, false) => RGBColor(185, 185, 185),
    };
    let r = o.radius * layout.scale;
    match o.kind {
        ObstacleKind::Sphere => {
            root.draw(&Circle::new(ip(layout.px(k, o.center)), r.round().max(1.0) as i32, fill.filled())).map_err(e)?;
        }
        ObstacleKind::Cylinder => {
            let (a, b) = (layout.px(k, add(o.center, scale(o.axis, -0.5 * o.length))), layout.px(k, add(o.center, scale(o.axis, 0.5 * o.length))));
            root.draw(&Circle::new(ip(a), r.round().max(1.0) as i32, fill.filled())).map_err(e)?;
            root.draw(&Circle::new(ip(b), r.round().max(1.0) as i32, fill.filled())).map_err(e)?;
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len = (dx * dx + dy * dy).sqrt();
            if len > 1e-9 {
                let (nx, ny) = (-dy / len * r, dx / len * r);
                let quad = vec![ip((a.0 + nx, a.1 + ny)), ip((b.0 + nx, b.1 + ny)), ip((b.0 - nx, b.1 - ny)), ip((a.0 - nx, a.1 - ny))];
                root.draw(&Polygon::new(quad, fill.filled())).map_err(e)?;
            }
        }
        ObstacleKind::Plane => {
            // In view coordinates (u, v) the wall is n_u (u - o_u) + n_v (v - o_v) = 0.
            let (nu, nv) = (o.axis[view.u], o.axis[view.v]);
            let norm = (nu * nu + nv * nv).sqrt();
            if norm < 1e-6 {
                return Ok(());
            }
            let c = layout.px(k, o.center);
            // Along the line: (-n_v, n_u) in (u, v), i.e. (-n_v, -n_u) in pixels (v points up).
            let (tx, ty) = (-nv / norm, -nu / norm);
            let reach = 2.0 * panel;
            let clip = |p: (f64, f64)| (p.0.clamp(x0 as f64 + 3.0, x1 as f64 - 3.0), p.1.clamp(y0 as f64 + 3.0, y1 as f64 - 3.0));
            // Keep the part inside the panel: step along the line and draw the points inside.
            let mut pts = Vec::new();
            for i in -200..=200 {
                let t = reach * i as f64 / 200.0;
                let p = (c.0 + t * tx, c.1 + t * ty);
                if p == clip(p) {
                    pts.push(ip(p));
                }
            }
            if pts.len() > 1 {
                root.draw(&PathElement::new(pts, fill.stroke_width(4))).map_err(e)?;
            }
        }
    }
    // The force on the obstacle.
    let h = &rec.header;
    let tip_len = ARROW_AT_MAX * h.length * crate::vec3::norm(o.force) / h.max_force;
    if tip_len > 0.0 {
        let at = o.contact.unwrap_or(o.center);
        let from = layout.px(k, at);
        let to = layout.px(k, add(at, scale(o.force, ARROW_AT_MAX * h.length / h.max_force)));
        let (dx, dy) = (to.0 - from.0, to.1 - from.1);
        if (dx * dx + dy * dy).sqrt() >= 2.0 {
            root.draw(&PathElement::new(vec![ip(from), ip(to)], RGBColor(20, 20, 20).stroke_width(2))).map_err(e)?;
            root.draw(&Circle::new(ip(to), 3, RGBColor(20, 20, 20).filled())).map_err(e)?;
        }
    }
    Ok(())
}

/// The frames a GIF shows: every `stride`-th and the last.
fn chosen_frames(count: usize, max: usize) -> Vec<usize> {
    let stride = count.div_ceil(max).max(1);
    let mut v: Vec<usize> = (0..count).step_by(stride).collect();
    if v.last() != Some(&(count - 1)) {
        v.push(count - 1);
    }
    v
}

/// The palette index no colour maps to: the unchanged pixels of a frame ([`delta`]).
const TRANSPARENT: u8 = 255;
/// Greys after the cube (216 + 39 = 255 colours, then [`TRANSPARENT`]).
const GREYS: u32 = 39;

/// The 256-entry palette: a 6x6x6 cube (levels 0, 51, ..., 255), then 39 greys, then the
/// transparent entry (black, never drawn).
fn palette() -> Vec<u8> {
    let mut p = Vec::with_capacity(768);
    for r in 0..6u8 {
        for g in 0..6u8 {
            for b in 0..6u8 {
                p.extend_from_slice(&[51 * r, 51 * g, 51 * b]);
            }
        }
    }
    for k in 0..GREYS {
        let v = ((k + 1) * 255 / (GREYS + 1)) as u8;
        p.extend_from_slice(&[v, v, v]);
    }
    p.extend_from_slice(&[0, 0, 0]);
    p
}

/// The palette index nearest to an RGB pixel (cube entry or grey, whichever is closer).
fn index_of(r: u8, g: u8, b: u8) -> u8 {
    let level = |c: u8| ((c as u32 + 25) / 51) as u8;
    let (lr, lg, lb) = (level(r), level(g), level(b));
    let cube = 36 * lr + 6 * lg + lb;
    let err = |x: u8, y: u8| (x as i32 - y as i32).pow(2);
    let e_cube = err(r, 51 * lr) + err(g, 51 * lg) + err(b, 51 * lb);
    let mean = (r as u32 + g as u32 + b as u32) / 3;
    let k = ((mean * (GREYS + 1) + 127) / 255).clamp(1, GREYS) - 1;
    let v = ((k + 1) * 255 / (GREYS + 1)) as u8;
    let e_grey = err(r, v) + err(g, v) + err(b, v);
    if e_grey < e_cube {
        216 + k as u8
    } else {
        cube
    }
}

/// The frame that turns `prev` into `cur` (both `w` x `h` palette indices) when drawn over it:
/// the bounding box of the pixels that differ, those that do not made [`TRANSPARENT`]. Returns
/// (left, top, width, height, indices); an unchanged frame is one transparent pixel.
fn delta(prev: &[u8], cur: &[u8], w: usize, h: usize) -> (usize, usize, usize, usize, Vec<u8>) {
    let rows: Vec<usize> = (0..h).filter(|&y| prev[y * w..(y + 1) * w] != cur[y * w..(y + 1) * w]).collect();
    let (Some(&top), Some(&bottom)) = (rows.first(), rows.last()) else {
        return (0, 0, 1, 1, vec![TRANSPARENT]);
    };
    let differs = |x: usize| (top..=bottom).any(|y| prev[y * w + x] != cur[y * w + x]);
    let left = (0..w).find(|&x| differs(x)).unwrap();
    let right = (0..w).rev().find(|&x| differs(x)).unwrap();
    let mut out = Vec::with_capacity((right - left + 1) * (bottom - top + 1));
    for y in top..=bottom {
        for x in left..=right {
            let (a, b) = (prev[y * w + x], cur[y * w + x]);
            out.push(if a == b { TRANSPARENT } else { b });
        }
    }
    (left, top, right - left + 1, bottom - top + 1, out)
}

/// Writes `rec` as an animated GIF; returns the number of frames written.
pub fn animate_gif(rec: &Recording, out: &Path, opts: &AnimateOptions) -> Result<usize, VisualError> {
    opts.validate()?;
    register_fonts();
    let (w, h) = opts.size();
    let layout = Layout::new(rec, (w / 3) as f64)?;
    let frames = chosen_frames(rec.frames.len(), opts.max_frames);
    let io = |e: std::io::Error| VisualError::new(format!("{}: {e}", out.display()));
    // Written beside `out` and moved into place when complete (crate::io::Output): a failed or
    // interrupted write leaves whatever was there.
    let file = crate::io::Output::create(&out.to_string_lossy(), &[])?;
    let pal = palette();
    let mut enc = gif::Encoder::new(file, w as u16, h as u16, &pal).map_err(VisualError::draw)?;
    enc.set_repeat(gif::Repeat::Infinite).map_err(VisualError::draw)?;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    let mut idx = vec![0u8; (w * h) as usize];
    let mut prev: Option<Vec<u8>> = None;
    for (c, &i) in frames.iter().enumerate() {
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            draw_frame(&root, rec, &layout, i)?;
            root.present().map_err(VisualError::draw)?;
        }
        for (o, px) in idx.iter_mut().zip(rgb.chunks_exact(3)) {
            *o = index_of(px[0], px[1], px[2]);
        }
        // Delay until the next shown frame at the chosen speed, in GIF's centiseconds (>= 2:
        // browsers slow shorter delays down); the last frame is held for 2 s.
        let delay = match frames.get(c + 1) {
            Some(&next) => ((rec.frames[next].rod.time - rec.frames[i].rod.time) / opts.speed * 100.0).round().clamp(2.0, 6000.0) as u16,
            None => 200,
        };
        // The first frame whole, then each frame's change over the one before (kept).
        let (left, top, fw, fh, buffer) = match &prev {
            None => (0, 0, w as usize, h as usize, idx.clone()),
            Some(p) => delta(p, &idx, w as usize, h as usize),
        };
        let frame = gif::Frame {
            left: left as u16,
            top: top as u16,
            width: fw as u16,
            height: fh as u16,
            delay,
            dispose: gif::DisposalMethod::Keep,
            transparent: prev.is_some().then_some(TRANSPARENT),
            buffer: std::borrow::Cow::Owned(buffer),
            ..gif::Frame::default()
        };
        enc.write_frame(&frame).map_err(VisualError::draw)?;
        match prev.as_mut() {
            Some(p) => p.copy_from_slice(&idx),
            None => prev = Some(idx.clone()),
        }
    }
    enc.into_inner().map_err(io)?.commit()?;
    Ok(frames.len())
}

/// Writes frame `i` of `rec` as a PNG.
pub fn frame_png(rec: &Recording, i: usize, out: &Path, opts: &AnimateOptions) -> Result<(), VisualError> {
    opts.validate()?;
    if i >= rec.frames.len() {
        return Err(VisualError::option("--frame", i, format!("0..{} (the recording has {} frames) or `last`", rec.frames.len(), rec.frames.len())));
    }
    register_fonts();
    let (w, h) = opts.size();
    let layout = Layout::new(rec, (w / 3) as f64)?;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        draw_frame(&root, rec, &layout, i)?;
        root.present().map_err(|err| VisualError::new(format!("{}: {err}", out.display())))?;
    }
    // Written to a temporary PNG beside `out` and moved into place when complete.
    crate::report::plot::write_png(out, &rgb, (w, h)).map_err(|e| VisualError::new(e.message))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_maps_its_own_colours_to_themselves() {
        let p = palette();
        assert_eq!(p.len(), 768);
        for k in 0..TRANSPARENT as usize {
            let (r, g, b) = (p[3 * k], p[3 * k + 1], p[3 * k + 2]);
            let j = index_of(r, g, b) as usize;
            assert_eq!((p[3 * j], p[3 * j + 1], p[3 * j + 2]), (r, g, b), "colour {k}");
        }
        // The worst error of a cube colour is half a level (25) per channel.
        let j = index_of(25, 200, 130) as usize;
        assert!((p[3 * j] as i32 - 25).abs() <= 26 && (p[3 * j + 1] as i32 - 200).abs() <= 26);
    }

    /// No colour maps to the transparent index; a delta drawn over the previous frame gives the
    /// current one, and covers only the rectangle that changed.
    #[test]
    fn a_delta_over_the_previous_frame_is_the_frame() {
        for c in (0..=255u8).step_by(5) {
            assert_ne!(index_of(c, c / 2, 255 - c), TRANSPARENT);
            assert_ne!(index_of(c, c, c), TRANSPARENT);
        }
        let (w, h) = (9, 6);
        let prev: Vec<u8> = (0..w * h).map(|i| (i % 7) as u8).collect();
        let mut cur = prev.clone();
        assert_eq!(delta(&prev, &cur, w, h), (0, 0, 1, 1, vec![TRANSPARENT]));
        cur[2 * w + 3] = 200;
        cur[4 * w + 6] = prev[4 * w + 6] + 1;
        let (left, top, fw, fh, buf) = delta(&prev, &cur, w, h);
        assert_eq!((left, top, fw, fh), (3, 2, 4, 3));
        let mut shown = prev.clone();
        for y in 0..fh {
            for x in 0..fw {
                let v = buf[y * fw + x];
                if v != TRANSPARENT {
                    shown[(top + y) * w + left + x] = v;
                }
            }
        }
        assert_eq!(shown, cur);
    }

    #[test]
    fn subsampling_keeps_the_last_frame() {
        assert_eq!(chosen_frames(5, 10), [0, 1, 2, 3, 4]);
        assert_eq!(chosen_frames(10, 4), [0, 3, 6, 9]);
        assert_eq!(chosen_frames(11, 4), [0, 3, 6, 9, 10]);
        assert_eq!(chosen_frames(1, 4), [0]);
    }
}
