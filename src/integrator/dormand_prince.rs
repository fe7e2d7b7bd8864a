//! The Dormand–Prince 5(4) pair (Dormand & Prince 1980), DOPRI5 and ode45, with the
//! 4th-order continuous extension of Hairer's CONTD5 (*Solving ODEs I*, §II.6).

// The loops index several parallel arrays by component; iterators would hide it.
#![allow(clippy::needless_range_loop)]

use super::explicit_rk::EmbeddedPair;
use super::Method;

/// The pair of the published results (ode45).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DormandPrince;

// Dense output coefficients of the 4th-order continuous extension (Hairer's CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Rows 0–3 of the continuous extension: the cubic Hermite interpolant of (y, f) at both
/// ends of the step (f0 at the start, f1 at the end), in Hairer's CONTD5 layout. With row
/// 4 zero it is the whole interpolant (ROS34PW2's dense output).
pub(super) fn hermite_rows<const N: usize>(
    dense: &mut [[f64; N]; 5],
    y: &[f64; N],
    y_new: &[f64; N],
    f0: &[f64; N],
    f1: &[f64; N],
    h: f64,
) {
    for i in 0..N {
        let ydiff = y_new[i] - y[i];
        let bspl = h * f0[i] - ydiff;
        dense[0][i] = y[i];
        dense[1][i] = ydiff;
        dense[2][i] = bspl;
        dense[3][i] = ydiff - h * f1[i] - bspl;
    }
}

impl EmbeddedPair for DormandPrince {
    const METHOD: Method = Method::Dopri5;
    const C: [f64; 5] = [1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0];
    const A2: [f64; 1] = [1.0 / 5.0];
    const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
    const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
    const A5: [f64; 4] = [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
    ];
    const A6: [f64; 5] = [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
    ];
    const B: [f64; 6] = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ];
    // Difference of the 5th- and 4th-order weights.
    const E: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];

    fn build_dense<const N: usize>(
        dense: &mut [[f64; N]; 5],
        y: &[f64; N],
        y_new: &[f64; N],
        k: &[[f64; N]; 7],
        h: f64,
    ) {
        hermite_rows(dense, y, y_new, &k[0], &k[6], h);
        for i in 0..N {
            dense[4][i] = h
                * (D1 * k[0][i]
                    + D3 * k[2][i]
                    + D4 * k[3][i]
                    + D5 * k[4][i]
                    + D6 * k[5][i]
                    + D7 * k[6][i]);
        }
    }

    fn dense_at<const N: usize>(d: &[[f64; N]; 5], theta: f64, out: &mut [f64; N]) {
        let theta1 = 1.0 - theta;
        for i in 0..N {
            out[i] = d[0][i]
                + theta * (d[1][i] + theta1 * (d[2][i] + theta * (d[3][i] + theta1 * d[4][i])));
        }
    }
}
