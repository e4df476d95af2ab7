//! The numerical extremes sweep as a test suite (issue 10, part 1): every
//! case of `sweep::cases` in every precision, every volume verified
//! watertight, every face's facing checked against an independent exact
//! predicate, and each scene validated per pixel on the renderer
//! (lavapipe / GL) against the CPU truth.
//!
//! Asserted: `Exact` is right on every face and has zero count or shadow
//! mismatches outside the band across the whole sweep; `Fast` and `F64`
//! are right on every face beyond their documented limits (the
//! `Precision` rustdoc), so a regression that makes them break earlier
//! fails; and the sweep reaches their failures (it has teeth). Their
//! failures inside the limits are recorded in the printed table.
//!
//! CI size: `cargo test --test extremes_sweep` (a few minutes, dev
//! profile). Full size, the table of docs/accuracy.md:
//! `cargo test --release --test extremes_sweep -- --ignored --nocapture`.

mod sweep;
use sweep::{cases, cpu_check, table, Case, Outcome, Size, PRECISIONS};

#[cfg(feature = "render")]
mod common;

#[cfg(feature = "render")]
fn gpu(case: &Case, o: &mut [Outcome; 3]) {
    let Some(r) = common::renderer() else { return };
    for (k, p) in PRECISIONS.into_iter().enumerate() {
        // with the same facing as exact the volume is the same, bit for bit
        if p == shadow_volume::Precision::Exact || o[k].wrong > 0 {
            let (outside, shadowed) = sweep::gpu_check(r, case, p);
            o[k].gpu_outside = Some(outside);
            o[k].gpu_shadowed = Some(shadowed);
        }
    }
}

#[cfg(not(feature = "render"))]
fn gpu(_: &Case, _: &mut [Outcome; 3]) {}

fn run(size: Size) -> String {
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for case in cases(size) {
        let mut o = PRECISIONS.map(|p| cpu_check(&case, p));
        gpu(&case, &mut o);
        let name = format!("{} {}", case.axis, case.param);
        for (p, r) in PRECISIONS.iter().zip(&o) {
            if r.not_watertight > 0 {
                failures.push(format!(
                    "{name} {p:?}: {} volumes not watertight",
                    r.not_watertight
                ));
            }
            if r.wrong_beyond_limit > 0 {
                failures.push(format!(
                    "{name} {p:?}: {} faces wrong beyond the documented limit (worst |det|/limit {:?})",
                    r.wrong_beyond_limit, r.worst
                ));
            }
        }
        if o[2].wrong > 0 {
            failures.push(format!("{name}: exact wrong on {} faces", o[2].wrong));
        }
        // a known renderer limit stays under its budget, and is dropped
        // once the case is clean
        let (budget, why) = case.known.map_or((0, ""), |k| (k.budget(size), k.why));
        match o[2].gpu_outside {
            Some(n) if n > budget => failures.push(format!(
                "{name}: exact has {n} mismatches outside the band (budget {budget}{})",
                if why.is_empty() {
                    String::new()
                } else {
                    format!(": {why}")
                }
            )),
            Some(0) if budget > 0 => failures.push(format!(
                "{name} is clean now but has a budget of {budget} ({why}): tighten the sweep"
            )),
            _ => {}
        }
        eprintln!(
            "{name}: fast {} f64 {} exact {} wrong; px {:?}",
            o[0].wrong,
            o[1].wrong,
            o[2].wrong,
            o.iter().map(|r| r.gpu_outside).collect::<Vec<_>>()
        );
        rows.push((case, o));
    }
    let t = table(&rows);
    println!("{t}");
    for (k, p) in PRECISIONS.iter().enumerate() {
        let worst = rows
            .iter()
            .filter_map(|(_, o)| o[k].worst)
            .fold(0f64, f64::max);
        println!("{p:?}: the wrong face closest to the limit has |det| = {worst:.3} × the limit");
    }
    // the sweep reaches the fast path's failures: the tilted wall at 1e-6
    let fast_fails = rows
        .iter()
        .filter(|(c, o)| c.axis == "tilted wall" && o[0].wrong > 0)
        .count();
    assert!(fast_fails > 0, "the sweep no longer finds Fast's failures");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    t
}

#[test]
fn extremes_sweep_ci() {
    run(Size::Ci);
}

/// The full sweep; writes its table to `target/extremes_sweep.md`.
#[test]
#[ignore = "full size: cargo test --release --test extremes_sweep -- --ignored"]
fn extremes_sweep_full() {
    let t = run(Size::Full);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/target/extremes_sweep.md");
    std::fs::write(path, t).expect("writes the table");
}

/// The relative depth step `Δz / z` at view distance `z` for a depth
/// value `d(z)` stored as `f32`: the distance to where the next smaller
/// representable depth lands.
fn f32_step(z: f64, depth: impl Fn(f64) -> f64, inverse: impl Fn(f64) -> f64) -> f64 {
    let d = depth(z) as f32;
    let next = f64::from(d.next_down());
    (inverse(next) - z).abs() / z
}

/// What the infinite far plane costs in depth precision. With a 24-bit
/// fixed-point standard depth (`d = (1 − n/z)·F/(F − n)`), moving the far
/// plane from `F = 100·n` to infinity gives up the codes beyond `F`:
/// `n/F` = 1% of the depth range (Everitt and Kilgard's figure). With
/// `f32` reverse-Z (`d = n/z`), the relative step is at most `2⁻²³` at
/// every distance from `n` to `1e7·n` and every near plane from 1e-5 to
/// 10: floats are as dense (relatively) at `n/F` as at 1, so the infinite
/// far plane costs nothing but the bit or so a finite far plane buys just
/// in front of it.
#[test]
fn the_infinite_far_plane_costs_no_depth_precision_in_float_reverse_z() {
    let ulp = 2f64.powi(-23);
    println!("| near | z | f32 reverse-Z ∞ Δz/z | f32 reverse-Z F=100n Δz/z | 24-bit standard F=100n Δz/z | 24-bit standard ∞ Δz/z |");
    println!("|---|---|---|---|---|---|");
    for n in [1e-5, 1e-2, 1.0, 10.0] {
        let far = 100.0 * n;
        let mut worst = 0f64;
        let mut z = n;
        while z < 1e7 * n {
            worst = worst.max(f32_step(z, |z| n / z, |d| n / d));
            z *= 1.137;
        }
        // one step plus the rounding of n/z itself
        assert!(
            worst <= 1.5 * ulp * (1.0 + 1e-6),
            "near {n}: worst step {worst:e}"
        );
        assert!(worst >= ulp * 0.5, "near {n}: worst step {worst:e}");
        for zf in [2.0 * n, 0.5 * far, 0.9 * far] {
            let inf = f32_step(zf, |z| n / z, |d| n / d);
            let fin = f32_step(
                zf,
                |z| n * (far - z) / (z * (far - n)),
                |d| n * far / (d * (far - n) + n),
            );
            // fixed point: 2^-24 steps of d = (1 - n/z) F/(F-n), and d = 1 - n/z
            let step = 2f64.powi(-24);
            let fixed_fin = step * zf * zf / n * (far - n) / far / zf;
            let fixed_inf = step * zf * zf / n / zf;
            println!(
                "| {n:e} | {zf:.1e} | {inf:.2e} | {fin:.2e} | {fixed_fin:.2e} | {fixed_inf:.2e} |"
            );
            // the infinite far plane costs at most a factor (F/(F − z)) in f32
            assert!(inf <= fin * far / (far - zf) * 2.0 + 1e-30, "{n} {zf}");
            assert!((fixed_inf / fixed_fin - far / (far - n)).abs() < 1e-9);
        }
    }
    // the classic figure: codes of a fixed-point standard depth beyond F
    let (n, far) = (1.0f64, 100.0f64);
    let beyond = 1.0 - (1.0 - n / far); // d(F) with an infinite far plane is 1 − n/F
    assert!((beyond - 0.01).abs() < 1e-12);
    println!(
        "24-bit fixed point, near 1: an infinite far plane leaves {:.1}% of the codes to z > 100",
        beyond * 100.0
    );
}
