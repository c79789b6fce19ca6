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

/// Deflection per unit pressure and per unit contact modulus at offset (x, y) from the centre
/// of a square cell of side `spacing_m`: I / π, in m. Multiply by p / E* to get metres.
pub fn square_cell_influence_m(x_m: f64, y_m: f64, spacing_m: f64) -> f64 {
    love_rectangle_integral_m(x_m, y_m, 0.5 * spacing_m, 0.5 * spacing_m) / std::f64::consts::PI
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

    #[test]
    fn symmetric_in_both_axes_and_in_swapping_them() {
        let s = 0.002;
        let v = square_cell_influence_m(0.0031, -0.0017, s);
        assert_eq!(v, square_cell_influence_m(-0.0031, 0.0017, s));
        assert!((v - square_cell_influence_m(-0.0017, 0.0031, s)).abs() < 1e-18);
    }
}
