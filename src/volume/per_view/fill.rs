//! The fill a volume costs: how many fragments its triangles rasterise,
//! counted on the CPU over the triangles as drawn — what scissoring,
//! culling and clamping ([`crate::volume::clamp_volume`]) save.
//!
//! Each triangle is clipped in homogeneous clip space to the view's sides
//! (`|x| ≤ w`, `|y| ≤ w`; a vertex at infinity is a point like any other
//! there), projected, and its pixel centres counted row by row from the
//! clipped polygon's span, centres on an edge included: every fragment a
//! rasteriser without depth or stencil test would shade, both windings
//! (volumes are drawn two-sided). Depth does not clip: the crate draws
//! volumes with unclipped depth where the adapter has it, and nothing
//! passes the near plane of an infinite projection that the sides keep.
//! wgpu's occlusion queries count samples that pass only on some backends
//! (a boolean on GL) and its pipeline statistics are not on every adapter,
//! so this count is the one reported on every backend.

use glam::{DVec4, Mat4};

use crate::volume::per_view::screen_bounds::ScreenRect;

/// Fragments the triangles `indices` (over homogeneous `positions`)
/// rasterise in a `width × height` image under `view_proj`, within
/// `scissor` (the whole image when `None`). Triangles with an index out of
/// range and a trailing partial triangle count nothing.
///
/// ```
/// use glam::Mat4;
/// use shadow_volume::volume::volume_fragments;
/// // a triangle covering the lower-left half of a 4 × 4 image, in clip space
/// let p = [[-1.0, -1.0, 0.5, 1.0], [1.0, -1.0, 0.5, 1.0], [-1.0, 1.0, 0.5, 1.0]];
/// assert_eq!(volume_fragments(&p, &[0, 1, 2], Mat4::IDENTITY, 4, 4, None), 10);
/// ```
#[must_use]
pub fn volume_fragments(
    positions: &[[f32; 4]],
    indices: &[u32],
    view_proj: Mat4,
    width: u32,
    height: u32,
    scissor: Option<ScreenRect>,
) -> u64 {
    let m = view_proj.as_dmat4();
    let rect = scissor.unwrap_or(ScreenRect {
        x: 0,
        y: 0,
        width,
        height,
    });
    let (x0, y0) = (rect.x.min(width), rect.y.min(height));
    let (x1, y1) = (
        rect.x.saturating_add(rect.width).min(width),
        rect.y.saturating_add(rect.height).min(height),
    );
    if x0 >= x1 || y0 >= y1 {
        return 0;
    }
    let mut total = 0u64;
    let mut poly: Vec<DVec4> = Vec::with_capacity(9);
    let mut next: Vec<DVec4> = Vec::with_capacity(9);
    for t in indices.chunks_exact(3) {
        let (Some(a), Some(b), Some(c)) = (
            positions.get(t[0] as usize),
            positions.get(t[1] as usize),
            positions.get(t[2] as usize),
        ) else {
            continue;
        };
        poly.clear();
        poly.extend([a, b, c].map(|p| m * DVec4::from_array(p.map(f64::from))));
        // Sutherland–Hodgman against w − x ≥ 0, w + x ≥ 0, w − y ≥ 0, w + y ≥ 0
        for plane in [
            DVec4::new(-1.0, 0.0, 0.0, 1.0),
            DVec4::new(1.0, 0.0, 0.0, 1.0),
            DVec4::new(0.0, -1.0, 0.0, 1.0),
            DVec4::new(0.0, 1.0, 0.0, 1.0),
        ] {
            next.clear();
            for i in 0..poly.len() {
                let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
                let (dp, dq) = (plane.dot(p), plane.dot(q));
                if dp >= 0.0 {
                    next.push(p);
                }
                if (dp >= 0.0) != (dq >= 0.0) {
                    next.push(p + (q - p) * (dp / (dp - dq)));
                }
            }
            std::mem::swap(&mut poly, &mut next);
            if poly.len() < 3 {
                break;
            }
        }
        if poly.len() < 3 {
            continue;
        }
        // to pixels; a vertex left at w = 0 is at x = y = 0 and bounds
        // nothing: drop the polygon (its area is a sliver at the horizon)
        let least = 1e-12 * poly.iter().map(|p| p.w.abs()).fold(0.0, f64::max);
        if poly.iter().any(|p| p.w <= least || !p.is_finite()) {
            continue;
        }
        let pts: Vec<(f64, f64)> = poly
            .iter()
            .map(|p| {
                (
                    (p.x / p.w + 1.0) * 0.5 * f64::from(width),
                    (1.0 - p.y / p.w) * 0.5 * f64::from(height),
                )
            })
            .collect();
        let (top, bottom) = pts
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
        // rows whose centre y + 0.5 lies in [top, bottom]
        let first = ((top - 0.5).ceil().max(f64::from(y0))) as u32;
        let last = ((bottom - 0.5).floor().min(f64::from(y1) - 1.0)).max(-1.0);
        if last < f64::from(first) {
            continue;
        }
        for row in first..=last as u32 {
            let y = f64::from(row) + 0.5;
            let (mut left, mut right) = (f64::MAX, f64::MIN);
            for i in 0..pts.len() {
                let (p, q) = (pts[i], pts[(i + 1) % pts.len()]);
                if (p.1 <= y && y <= q.1) || (q.1 <= y && y <= p.1) {
                    let x = if p.1 == q.1 {
                        (left.min(p.0).min(q.0), right.max(p.0).max(q.0))
                    } else {
                        let x = p.0 + (q.0 - p.0) * (y - p.1) / (q.1 - p.1);
                        (left.min(x), right.max(x))
                    };
                    (left, right) = x;
                }
            }
            if left > right {
                continue;
            }
            // columns whose centre x + 0.5 lies in [left, right]
            let c0 = (left - 0.5).ceil().max(f64::from(x0));
            let c1 = (right - 0.5).floor().min(f64::from(x1) - 1.0);
            if c1 >= c0 {
                total += (c1 - c0) as u64 + 1;
            }
        }
    }
    total
}
