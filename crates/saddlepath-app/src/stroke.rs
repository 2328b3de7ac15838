//! Freehand strokes: validated and resampled to evenly spaced points along their length.

use crate::error::{AppError, AppResult};

/// Raw strokes longer than this are thinned (every n-th sample) before resampling, so a
/// 20,000-sample stroke costs no more than a short one.
pub const MAX_RAW_SAMPLES: usize = 4_000;

/// `count` points evenly spaced by arc length along the polyline `raw`, first and last included.
///
/// `min_length` is the shortest stroke accepted, in the same units (the canvas passes a few
/// pixels' worth, so a click with no movement is refused).
///
/// # Errors
/// [`AppError::Stroke`] for non-finite samples, fewer than two distinct samples, a stroke shorter
/// than `min_length`, or `count < 2`.
pub fn resample(raw: &[[f64; 2]], count: usize, min_length: f64) -> AppResult<Vec<[f64; 2]>> {
    if count < 2 {
        return Err(AppError::Stroke("a path needs at least 2 points".into()));
    }
    if raw.iter().flatten().any(|v| !v.is_finite()) {
        return Err(AppError::Stroke(
            "the stroke has a non-finite coordinate".into(),
        ));
    }
    let thinned = thin(raw);
    let mut points: Vec<[f64; 2]> = Vec::with_capacity(thinned.len());
    for p in thinned {
        if points.last() != Some(&p) {
            points.push(p);
        }
    }
    if points.len() < 2 {
        return Err(AppError::Stroke(
            "a click is not a stroke: press, move and release to draw a path".into(),
        ));
    }
    let mut cumulative = Vec::with_capacity(points.len());
    let mut length = 0.0;
    cumulative.push(0.0);
    for w in points.windows(2) {
        length += distance(w[0], w[1]);
        cumulative.push(length);
    }
    if length.is_nan() || length < min_length || length <= 0.0 {
        return Err(AppError::Stroke(
            "the stroke is too short: draw a longer path".into(),
        ));
    }
    let mut out = Vec::with_capacity(count);
    let mut segment = 0;
    for j in 0..count {
        let target = length * j as f64 / (count - 1) as f64;
        while segment + 2 < points.len() && cumulative[segment + 1] < target {
            segment += 1;
        }
        let (a, b) = (points[segment], points[segment + 1]);
        let span = cumulative[segment + 1] - cumulative[segment];
        let u = if span > 0.0 {
            ((target - cumulative[segment]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push([a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]);
    }
    if let (Some(last), Some(end)) = (out.last_mut(), points.last()) {
        *last = *end;
    }
    Ok(out)
}

/// True when the stroke ends within 15 % of its extent of where it started.
#[must_use]
pub fn is_closed(points: &[[f64; 2]]) -> bool {
    let (Some(first), Some(last)) = (points.first(), points.last()) else {
        return false;
    };
    let extent = points
        .iter()
        .map(|p| distance(*p, *first))
        .fold(0.0, f64::max);
    extent > 0.0 && distance(*first, *last) <= 0.15 * extent
}

fn thin(raw: &[[f64; 2]]) -> Vec<[f64; 2]> {
    if raw.len() <= MAX_RAW_SAMPLES {
        return raw.to_vec();
    }
    let step = raw.len().div_ceil(MAX_RAW_SAMPLES);
    let mut out: Vec<[f64; 2]> = raw.iter().step_by(step).copied().collect();
    if let Some(last) = raw.last()
        && out.last() != Some(last)
    {
        out.push(*last);
    }
    out
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampled_points_are_evenly_spaced() {
        let raw = [[0.0, 0.0], [0.1, 0.0], [1.0, 0.0], [1.0, 1.0]];
        let out = resample(&raw, 9, 0.01).expect("valid");
        assert_eq!(out.len(), 9, "count");
        for w in out.windows(2) {
            assert!((distance(w[0], w[1]) - 0.25).abs() < 1e-12, "spacing {w:?}");
        }
        assert_eq!(out[0], [0.0, 0.0], "starts at the start");
        assert_eq!(out[8], [1.0, 1.0], "ends at the end");
    }

    #[test]
    fn a_click_is_refused() {
        assert!(resample(&[[0.5, 0.5]; 3], 10, 0.0).is_err(), "no movement");
        assert!(resample(&[], 10, 0.0).is_err(), "empty");
        assert!(
            resample(&[[0.0, 0.0], [1e-6, 0.0]], 10, 0.01).is_err(),
            "too short"
        );
    }

    #[test]
    fn nan_is_refused() {
        assert!(
            resample(&[[0.0, 0.0], [f64::NAN, 1.0], [1.0, 1.0]], 10, 0.0).is_err(),
            "NaN"
        );
    }

    #[test]
    fn a_huge_stroke_is_thinned_and_resampled() {
        let raw: Vec<[f64; 2]> = (0..20_000)
            .map(|i| {
                let t = f64::from(i) / 20_000.0 * std::f64::consts::TAU;
                [t.cos(), t.sin()]
            })
            .collect();
        let out = resample(&raw, 60, 0.01).expect("valid");
        assert_eq!(out.len(), 60, "count");
        assert!(is_closed(&out), "a full circle is closed");
    }
}
