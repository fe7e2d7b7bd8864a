//! The Tsitouras 5(4) pair (Ch. Tsitouras, "Runge–Kutta pairs of order 5(4) satisfying
//! only the first column simplifying assumption", *Computers & Mathematics with
//! Applications* 62 (2011) 770–775), with its 4th-order continuous extension. The
//! coefficients are the paper's, to 16 digits as tabulated in OrdinaryDiffEq's Tsit5.
//! Its principal error coefficients are smaller than DOPRI5's for about the same work.

// The loops index several parallel arrays by component; iterators would hide it.
#![allow(clippy::needless_range_loop)]
// The coefficients are typed as published, digit for digit.
#![allow(clippy::excessive_precision)]

use super::explicit_rk::EmbeddedPair;
use super::Method;

/// Tsit5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Tsitouras;

/// The continuous extension y(t_n + θh) = y_n + h Σ_i b_i(θ) k_i with
/// b_i(θ) = Σ_p R[i][p−1] θ^p (p = 1..4).
const R: [[f64; 4]; 7] = [
    [
        1.0,
        -2.763706197274826,
        2.9132554618219126,
        -1.0530884977290216,
    ],
    [0.0, 0.13169999999999998, -0.2234, 0.1017],
    [
        0.0,
        3.9302962368947516,
        -5.941033872131505,
        2.490627285651253,
    ],
    [
        0.0,
        -12.411077166933676,
        30.33818863028232,
        -16.548102889244902,
    ],
    [0.0, 37.50931341651104, -88.1789048947664, 47.37952196281928],
    [
        0.0,
        -27.896526289197286,
        65.09189467479366,
        -34.87065786149661,
    ],
    [0.0, 1.5, -4.0, 2.5],
];

impl EmbeddedPair for Tsitouras {
    const METHOD: Method = Method::Tsit5;
    const C: [f64; 5] = [0.161, 0.327, 0.9, 0.9800255409045097, 1.0];
    const A2: [f64; 1] = [0.161];
    const A3: [f64; 2] = [-0.008480655492356989, 0.335480655492357];
    const A4: [f64; 3] = [2.897153057105493, -6.359448489975075, 4.3622954328695815];
    const A5: [f64; 4] = [
        5.325864828439257,
        -11.748883564062828,
        7.4955393428898365,
        -0.09249506636175525,
    ];
    const A6: [f64; 5] = [
        5.86145544294642,
        -12.92096931784711,
        8.159367898576159,
        -0.071584973281401,
        -0.028269050394068383,
    ];
    const B: [f64; 6] = [
        0.09646076681806523,
        0.01,
        0.4798896504144996,
        1.379008574103742,
        -3.290069515436081,
        2.324710524099774,
    ];
    const E: [f64; 7] = [
        -0.00178001105222577714,
        -0.0008164344596567469,
        0.007880878010261995,
        -0.1447110071732629,
        0.5823571654525552,
        -0.45808210592918697,
        1.0 / 66.0,
    ];

    fn build_dense<const N: usize>(
        dense: &mut [[f64; N]; 5],
        y: &[f64; N],
        _y_new: &[f64; N],
        k: &[[f64; N]; 7],
        h: f64,
    ) {
        for i in 0..N {
            dense[0][i] = y[i];
            for p in 0..4 {
                let mut sum = 0.0;
                for (stage, r) in R.iter().enumerate() {
                    sum += r[p] * k[stage][i];
                }
                dense[p + 1][i] = h * sum;
            }
        }
    }

    fn dense_at<const N: usize>(d: &[[f64; N]; 5], theta: f64, out: &mut [f64; N]) {
        for i in 0..N {
            out[i] = d[0][i]
                + theta * (d[1][i] + theta * (d[2][i] + theta * (d[3][i] + theta * d[4][i])));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The published tableau is consistent: each row sums to its node, the weights and
    /// the error weights to 1 and 0, and the continuous extension ends on the weights.
    #[test]
    fn the_tableau_is_consistent() {
        let rows: [&[f64]; 5] = [
            &Tsitouras::A2,
            &Tsitouras::A3,
            &Tsitouras::A4,
            &Tsitouras::A5,
            &Tsitouras::A6,
        ];
        for (row, c) in rows.iter().zip(Tsitouras::C) {
            let sum: f64 = row.iter().sum();
            assert!((sum - c).abs() < 1e-14, "row sums to {sum}, node {c}");
        }
        assert!((Tsitouras::B.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        assert!(Tsitouras::E.iter().sum::<f64>().abs() < 1e-14);
        for (stage, r) in R.iter().enumerate() {
            let at_one: f64 = r.iter().sum();
            let weight = Tsitouras::B.get(stage).copied().unwrap_or(0.0);
            assert!(
                (at_one - weight).abs() < 1e-13,
                "stage {stage}: {at_one} vs {weight}"
            );
        }
    }
}
