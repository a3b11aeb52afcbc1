//! The laminar plane jet's similarity laws: Bickley's free jet and the second-order
//! momentum flux of a jet from a slot in a wall.

/// The laminar plane jet's similarity law (Bickley 1937; Schlichting, Boundary-Layer Theory,
/// sec. 11.2): at distance s from a virtual origin, for kinematic momentum flux K and viscosity
/// nu, u = u_max sech^2(xi) with u_max = 0.4543 (K^2 / (nu s))^(1/3) and
/// xi = 0.2752 (K / nu^2)^(1/3) y / s^(2/3), so the half-width (u = u_max / 2 at xi = 0.8814) is
/// 3.203 (nu^2 s^2 / K)^(1/3). Returns (u_max, half-width).
pub fn bickley(k: f64, nu: f64, s: f64) -> (f64, f64) {
    let u_max = 0.4543 * (k * k / (nu * s)).cbrt();
    let half = 2f64.sqrt().acosh() / 0.2752 * (nu * nu * s * s / k).cbrt();
    (u_max, half)
}

/// The volume flux of Bickley's jet at distance s from its virtual origin, for kinematic
/// momentum flux K and viscosity nu: Q = integral of u dy = 2 u_max / (0.2752 (K / nu^2)^(1/3)
/// / s^(2/3)) = (36 K nu s)^(1/3) = 3.302 (K nu s)^(1/3) (m^2/s). It grows as s^(1/3): the jet
/// draws in ambient fluid at dQ/ds / 2 = 0.550 (K nu)^(1/3) s^(-2/3) on each side.
pub fn bickley_volume_flux(k: f64, nu: f64, s: f64) -> f64 {
    (36.0 * k * nu * s).cbrt()
}

/// The coefficient c of [`wall_jet_momentum_ratio`]: (3 sqrt 3 / 2) (3.302 / 3)^2.
pub const WALL_JET_MOMENTUM_DECAY: f64 = 3.147_48;

/// The momentum flux J(x) of a laminar plane jet from a slot in a wall, at distance x from the
/// wall, over its far-field value J_inf, to second order in an unbounded fluid:
/// ```text
/// J(x) / J_inf = 1 + c (nu^2 / (J_inf x))^(1/3),   c = (3 sqrt 3 / 2) (3.302 / 3)^2 = 3.147.
/// ```
/// The jet entrains from the potential flow of a line sink beside the wall,
/// psi = A r^(1/3) cos(theta / 3 + pi / 3), A = 3.302 (J nu)^(1/3), which runs back towards the
/// wall beside it: the jet takes in negative momentum and its own flux falls towards J_inf as
/// x^(-1/3) (the decay W. Schneider analysed, J. Fluid Mech. 154, 1985; c derived here and
/// checked by the test below). At Re = 30 it is 1.163 at 10 b and 1.103 at 40 b.
pub fn wall_jet_momentum_ratio(j_inf: f64, nu: f64, x: f64) -> f64 {
    1.0 + WALL_JET_MOMENTUM_DECAY * (nu * nu / (j_inf * x)).cbrt()
}

/// Local power-law exponents (d ln u_max / d ln x, d ln y_half / d ln x) at x of Bickley's laws
/// carried by the second-order momentum flux of [`wall_jet_momentum_ratio`]: with
/// e = d ln J / d ln x = -(1/3) (r - 1) / r, r = J / J_inf, they are -1/3 + 2 e / 3 and
/// 2/3 - e / 3.
pub fn wall_jet_local_exponents(j_inf: f64, nu: f64, x: f64) -> (f64, f64) {
    let r = wall_jet_momentum_ratio(j_inf, nu, x);
    let e = -(r - 1.0) / (3.0 * r);
    (-1.0 / 3.0 + 2.0 * e / 3.0, 2.0 / 3.0 - e / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The law conserves the momentum flux: int u^2 dy = u_max^2 * (4/3) / (0.2752 (K/nu^2)^(1/3)
    /// / s^(2/3)) = K at every s, and the half-width is 0.8814 / xi-scale.
    #[test]
    fn bickley_law_conserves_momentum() {
        let (k, nu) = (2e-4, 6.6667e-5);
        for s in [0.05, 0.2, 1.0] {
            let (u, b) = bickley(k, nu, s);
            let scale = 0.2752 * (k / (nu * nu)).cbrt() / s.powf(2.0 / 3.0);
            let flux = u * u * 4.0 / 3.0 / scale;
            assert!((flux / k - 1.0).abs() < 2e-3, "{flux} vs {k}");
            assert!((b * scale - 2f64.sqrt().acosh()).abs() < 1e-3);
        }
    }

    /// The constant of `wall_jet_momentum_ratio`, from the potential flow itself: the outer
    /// flow's int (u_x^2 - u_y^2) / 2 dy along a section x = 1 (velocities by finite
    /// differences of psi, both sides), -c (J nu)^(2/3), and, apart, the x-momentum the jet
    /// takes in beside it from x = 1 on, int 2 u_x u_y dx, +c (J nu)^(2/3) = J(1) - J_inf: the
    /// two balances agree. Both within 0.1 %.
    #[test]
    fn wall_jet_momentum_decay_constant() {
        let a = 3.302; // (J nu)^(1/3) = 1
        let psi = |x: f64, y: f64| {
            let (r, th) = (x.hypot(y), y.atan2(x));
            a * r.cbrt() * (th / 3.0 + std::f64::consts::FRAC_PI_3).cos()
        };
        let vel = |x: f64, y: f64| {
            let d = 1e-9 * x.hypot(y);
            let u = (psi(x, y + d) - psi(x, y - d)) / (2.0 * d);
            let v = -(psi(x + d, y) - psi(x - d, y)) / (2.0 * d);
            (u, v)
        };
        // y = tan(t), t = (pi / 2) (1 - w^3): dy = sec^2 t (3 pi / 2) w^2 dw, which takes out
        // the integrand's cos(t)^(-2/3) at t -> pi / 2 (y -> infinity).
        let n = 200_000;
        let half_pi = std::f64::consts::FRAC_PI_2;
        let section: f64 = (0..n)
            .map(|k| {
                let w = (k as f64 + 0.5) / n as f64;
                let t = half_pi * (1.0 - w.powi(3));
                let (u, v) = vel(1.0, t.tan());
                0.5 * (u * u - v * v) / t.cos().powi(2) * 3.0 * half_pi * w * w / n as f64
            })
            .sum::<f64>()
            * 2.0;
        // x = 1 / s^3 (s in (0, 1]): dx = 3 s^-4 ds, the integrand x^(-4/3) becomes 3 ds.
        let intake: f64 = (0..n)
            .map(|k| {
                let s = (k as f64 + 0.5) / n as f64;
                let x = s.powi(-3);
                let (u, v) = vel(x, 1e-6 * x); // just above the axis
                2.0 * u * v * 3.0 * s.powi(-4) / n as f64
            })
            .sum();
        let c = WALL_JET_MOMENTUM_DECAY;
        assert!((section / -c - 1.0).abs() < 1e-3, "section {section} vs -{c}");
        assert!((intake / c - 1.0).abs() < 1e-3, "intake {intake} vs {c}");
        // Re = 30, J = 0.8 U0^2 b: the figures quoted in the doc.
        let (u0, b) = (0.1, 0.02);
        let (j, nu) = (0.8 * u0 * u0 * b, u0 * b / 30.0);
        assert!((wall_jet_momentum_ratio(j, nu, 10.0 * b) - 1.163).abs() < 1e-3);
        assert!((wall_jet_momentum_ratio(j, nu, 40.0 * b) - 1.103).abs() < 1e-3);
        let (nu10, nb10) = wall_jet_local_exponents(j, nu, 10.0 * b);
        let (nu40, nb40) = wall_jet_local_exponents(j, nu, 40.0 * b);
        assert!((nu10 + 0.364).abs() < 1e-3 && (nu40 + 0.354).abs() < 1e-3, "{nu10} {nu40}");
        assert!((nb10 - 0.682).abs() < 1e-3 && (nb40 - 0.677).abs() < 1e-3, "{nb10} {nb40}");
    }
}
