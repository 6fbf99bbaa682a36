//! Splitting a wide band into overlapping sub-bands, each identified on its own and merged.
//!
//! One LSCF model over a wide band (10–1500 Hz, 20 modes or more, a mass line decades above
//! the floor) needs an order far above what the stabilisation diagram of a default run
//! offers, and its z-domain basis (`Δt = 1/(2 f_max)`) crowds the low-frequency modes onto a
//! few degrees of the unit circle. Practice (PolyMAX's "frequency bands") splits the band:
//! each sub-band spans at most a frequency ratio of [`RATIO`] (and at least [`MIN_LINES`]
//! lines), consecutive sub-bands overlap by [`OVERLAP`] of their width, and each keeps only
//! the modes of its **core**: the part nearer to its own centre than to the neighbour's (the
//! overlaps are cut in the middle), so a mode near a sub-band's edge is taken from the
//! neighbour that sees it well inside. Modes of two sub-bands closer than the clustering
//! tolerance are merged afterwards.

/// Largest frequency ratio `hi/lo` of a sub-band.
pub(crate) const RATIO: f64 = 2.0;
/// Fewest lines of a sub-band (the low end of a band, where a ratio of 2 holds few lines).
pub(crate) const MIN_LINES: usize = 160;
/// Overlap of consecutive sub-bands, as a fraction of the lower one's width.
pub(crate) const OVERLAP: f64 = 0.4;

/// One sub-band: its lines' range and its core \[Hz\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SubBand {
    pub lo: f64,
    pub hi: f64,
    pub core: (f64, f64),
}

/// The sub-bands of `band` with a mean line spacing `df` \[Hz\]; one sub-band if the band
/// is narrow enough.
pub(crate) fn split(band: (f64, f64), df: f64) -> Vec<SubBand> {
    let (f_lo, f_hi) = band;
    let mut edges: Vec<(f64, f64)> = Vec::new();
    let mut a = f_lo;
    loop {
        let mut b = (a * RATIO).max(a + MIN_LINES as f64 * df);
        // do not leave a sliver: the last sub-band takes the rest
        if b >= f_hi || (f_hi - b) < 0.5 * (b - a) {
            b = f_hi;
        }
        edges.push((a, b));
        if b >= f_hi {
            break;
        }
        a = b - OVERLAP * (b - a);
    }
    let n = edges.len();
    (0..n)
        .map(|i| {
            let lo = if i == 0 {
                f_lo
            } else {
                0.5 * (edges[i].0 + edges[i - 1].1)
            };
            let hi = if i + 1 == n {
                f_hi
            } else {
                0.5 * (edges[i + 1].0 + edges[i].1)
            };
            SubBand {
                lo: edges[i].0,
                hi: edges[i].1,
                core: (lo, hi),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cores_tile_the_band_inside_their_subbands() {
        for (band, df) in [
            ((10.0, 1500.0), 0.5),
            ((50.0, 450.0), 0.25),
            ((100.0, 150.0), 0.5),
        ] {
            let s = split(band, df);
            assert_eq!(s[0].core.0, band.0);
            assert_eq!(s.last().unwrap().core.1, band.1);
            for w in s.windows(2) {
                assert_eq!(w[0].core.1, w[1].core.0);
                // the core boundary lies well inside both sub-bands
                let margin = (w[0].hi - w[0].core.1).min(w[1].core.0 - w[1].lo);
                assert!(margin > 0.15 * (w[0].hi - w[0].lo), "{s:?}");
            }
            for b in &s {
                assert!(b.lo <= b.core.0 && b.core.1 <= b.hi && b.hi <= band.1);
            }
        }
        assert_eq!(split((100.0, 150.0), 0.5).len(), 1);
    }
}
