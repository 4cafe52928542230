//! The Halton sequence: a low-discrepancy set of points that spreads the global start evenly
//! over the box of the decision variables.
use crate::design::Bound;

/// Radical inverse of `i` in base `b` (the Halton sequence's coordinate).
fn radical_inverse(mut i: usize, b: usize) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= b as f64;
        r += f * (i % b) as f64;
        i /= b;
    }
    r
}

/// Points 1..=count of the Halton sequence in the box of `vars` (at most 12 variables: one
/// prime base each).
pub fn halton(vars: &[Bound], count: usize) -> Vec<Vec<f64>> {
    const PRIMES: [usize; 12] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37];
    (1..=count)
        .map(|i| {
            vars.iter()
                .enumerate()
                .map(|(k, v)| v.lower + radical_inverse(i, PRIMES[k]) * (v.upper - v.lower))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Halton points in base 2 and 3 are the textbook ones and stay inside the box.
    #[test]
    fn halton_points() {
        let b = |lo, hi| Bound {
            name: String::new(),
            lower: lo,
            upper: hi,
        };
        let p = halton(&[b(0.0, 1.0), b(10.0, 20.0)], 3);
        let expected = [[0.5, 1.0 / 3.0], [0.25, 2.0 / 3.0], [0.75, 1.0 / 9.0]];
        for (p, e) in p.iter().zip(expected) {
            assert!((p[0] - e[0]).abs() < 1e-15 && (p[1] - 10.0 - 10.0 * e[1]).abs() < 1e-12);
        }
    }
}
