//! Love's influence coefficients: the surface deflection of an elastic half-space under uniform
//! pressure on a rectangle (Love 1929; Johnson, Contact Mechanics, eq. 3.25).

/// ∫∫ over the rectangle |ξ| ≤ a, |η| ≤ b of dξ dη / √((x − ξ)² + (y − η)²), in m.
///
/// The deflection at (x, y) under pressure p on that rectangle is u = p · I / (π E*). The
/// antiderivative is F(X, Y) = X asinh(Y/|X|) + Y asinh(X/|Y|) (the logarithmic terms of the
/// textbook form cancel between the four corners), which stays accurate for both signs and
/// far from the rectangle.
pub fn love_rectangle_integral_m(x_m: f64, y_m: f64, half_a_m: f64, half_b_m: f64) -> f64 {
    let corner = |x: f64, y: f64| x_term(x, y) + x_term(y, x);
    corner(x_m + half_a_m, y_m + half_b_m)
        - corner(x_m + half_a_m, y_m - half_b_m)
        - corner(x_m - half_a_m, y_m + half_b_m)
        + corner(x_m - half_a_m, y_m - half_b_m)
}

/// X asinh(Y/|X|), with its limit 0 at X = 0.
fn x_term(x: f64, y: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x * (y / x.abs()).asinh()
    }
}

/// From this many cell sides away (along either axis) a square cell's integral is taken by
/// Gauss–Legendre quadrature ([`gauss_square_integral_m`]).
const QUADRATURE_FROM_CELLS: f64 = 10.0;

/// Deflection per unit pressure and per unit contact modulus at offset (x, y) from the centre
/// of a square cell of side `spacing_m`: I / π, in m. Multiply by p / E* to get metres.
///
/// Near the cell I is Love's closed form; from `QUADRATURE_FROM_CELLS` sides away it is the
/// 4 × 4-point Gauss–Legendre rule, 16 square roots where the closed form takes eight
/// inverse hyperbolic sines, and more accurate there: the closed form's four corner terms
/// cancel to (Δ/r)² of their size, the rule's error falls as (Δ/4r)⁸ (tested against a 12 × 12
/// rule). All but a few dozen of a grid's kernel coefficients are that far.
pub fn square_cell_influence_m(x_m: f64, y_m: f64, spacing_m: f64) -> f64 {
    let half_m = 0.5 * spacing_m;
    let integral_m = if x_m.abs().max(y_m.abs()) >= QUADRATURE_FROM_CELLS * spacing_m {
        gauss_square_integral_m(x_m, y_m, half_m, &GAUSS_LEGENDRE_4)
    } else {
        love_rectangle_integral_m(x_m, y_m, half_m, half_m)
    };
    integral_m / std::f64::consts::PI
}

/// The 4-point Gauss–Legendre rule on [−1, 1]: (node, weight).
const GAUSS_LEGENDRE_4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
];

/// ∫∫ over the square |ξ|, |η| ≤ `half_m` of dξ dη / √((x − ξ)² + (y − η)²) by the product of
/// the N-point Gauss–Legendre `rule` with itself: for a point at distance r from the square's
/// centre the integrand is analytic within r of it, so the error falls as (half / 2r)^(2N).
fn gauss_square_integral_m(x_m: f64, y_m: f64, half_m: f64, rule: &[(f64, f64)]) -> f64 {
    let mut sum = 0.0;
    for &(s, ws) in rule {
        let dx = x_m - half_m * s;
        for &(t, wt) in rule {
            let dy = y_m - half_m * t;
            sum += ws * wt / (dx * dx + dy * dy).sqrt();
        }
    }
    sum * half_m * half_m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_of_a_square_matches_the_closed_form() {
        // u = (8 ln(1+√2)/π) p a / E* with a the half-width (docs/model.md#exact-solutions).
        // The constant is 2.2443994… (not 2.2441, which is off in the fourth decimal).
        let a = 0.0011;
        let exact = 8.0 * (1.0 + 2f64.sqrt()).ln() / std::f64::consts::PI * a;
        let got = square_cell_influence_m(0.0, 0.0, 2.0 * a);
        assert!(((got - exact) / exact).abs() < 1e-12, "{got} vs {exact}");
        assert!(((got / a - 2.244_399_409) / 2.244_399_409).abs() < 1e-9);
    }

    #[test]
    fn far_field_tends_to_a_point_load() {
        // Far away, the cell acts as a point force p Δ² with u = p Δ² / (π E* r).
        let spacing = 0.01;
        for r in [1.0, 3.7, 10.0] {
            let got = square_cell_influence_m(r * 0.6, r * 0.8, spacing);
            let point = spacing * spacing / (std::f64::consts::PI * r);
            assert!(
                ((got - point) / point).abs() < 1e-5,
                "r = {r}: {got} {point}"
            );
        }
    }

    /// From ten cells away the 4 × 4 rule agrees with a 12 × 12 one (whose error is below
    /// f64 rounding there) to 1e-12 relative, and the closed form to 1e-10 out to 400 cells,
    /// where its corner terms cancel to a part in 10⁵; at the switch the two forms meet to
    /// 1e-12.
    /// The 12-point Gauss–Legendre rule on [−1, 1], the reference for the 4-point one.
    const GAUSS_LEGENDRE_12: [(f64, f64); 12] = [
        (-0.981_560_634_246_719_3, 0.047_175_336_386_511_83),
        (-0.904_117_256_370_474_9, 0.106_939_325_995_318_4),
        (-0.769_902_674_194_304_7, 0.160_078_328_543_346_2),
        (-0.587_317_954_286_617_4, 0.203_167_426_723_065_9),
        (-0.367_831_498_998_180_2, 0.233_492_536_538_354_8),
        (-0.125_233_408_511_468_9, 0.249_147_045_813_402_8),
        (0.125_233_408_511_468_9, 0.249_147_045_813_402_8),
        (0.367_831_498_998_180_2, 0.233_492_536_538_354_8),
        (0.587_317_954_286_617_4, 0.203_167_426_723_065_9),
        (0.769_902_674_194_304_7, 0.160_078_328_543_346_2),
        (0.904_117_256_370_474_9, 0.106_939_325_995_318_4),
        (0.981_560_634_246_719_3, 0.047_175_336_386_511_83),
    ];

    #[test]
    fn far_cells_are_integrated_by_quadrature() {
        let h = 0.0022;
        for (i, j) in [
            (10, 0),
            (10, 10),
            (0, 11),
            (13, 5),
            (40, 17),
            (120, 3),
            (400, 0),
            (300, 300),
        ] {
            let (x, y) = (i as f64 * h, j as f64 * h);
            let four = gauss_square_integral_m(x, y, 0.5 * h, &GAUSS_LEGENDRE_4);
            let twelve = gauss_square_integral_m(x, y, 0.5 * h, &GAUSS_LEGENDRE_12);
            let closed = love_rectangle_integral_m(x, y, 0.5 * h, 0.5 * h);
            assert!(
                (four / twelve - 1.0).abs() < 1e-12,
                "({i}, {j}): {four} {twelve}"
            );
            assert!(
                (closed / twelve - 1.0).abs() < 1e-10,
                "({i}, {j}): {closed} {twelve}"
            );
            let tolerance = if i.max(j) <= 11 { 1e-12 } else { 1e-10 };
            assert!(
                (square_cell_influence_m(x, y, h) * std::f64::consts::PI / closed - 1.0).abs()
                    < tolerance,
                "({i}, {j})"
            );
        }
    }

    #[test]
    fn symmetric_in_both_axes_and_in_swapping_them() {
        let s = 0.002;
        let v = square_cell_influence_m(0.0031, -0.0017, s);
        assert_eq!(v, square_cell_influence_m(-0.0031, 0.0017, s));
        assert!((v - square_cell_influence_m(-0.0017, 0.0031, s)).abs() < 1e-18);
    }
}
