//! Time-step control and the explicit schemes' stage updates.
//!
//! The integrated state of a fluid particle is s = (x, y, u, v, rho) with ds/dt =
//! (u, v, du/dt, dv/dt, drho/dt); the right-hand side comes from equations.rs.

/// The integrated state of one particle: x, y, u, v, rho.
pub type State = [f64; 5];

/// The adaptive step
/// ```text
/// dt = min( cfl h / (c0 + max|v|),  k_visc h^2 / nu,  0.25 sqrt(h / max|a|) ):
/// ```
/// acoustic (CFL), viscous diffusion and body-force limits.
///
/// k_visc depends on the viscous operator: see [`super::model::Viscosity::dt_factor`].
pub fn time_step(cfl: f64, k_visc: f64, h: f64, c0: f64, nu: f64, v_max: f64, a_max: f64) -> f64 {
    let [acoustic, viscous, force] = step_limits(cfl, k_visc, h, c0, nu, v_max, a_max);
    acoustic.min(viscous).min(force)
}

/// The three limits of [`time_step`] apart: [acoustic, viscous, body force] (infinite where
/// nu or max|a| is zero).
pub fn step_limits(cfl: f64, k_visc: f64, h: f64, c0: f64, nu: f64, v_max: f64, a_max: f64) -> [f64; 3] {
    let acoustic = cfl * h / (c0 + v_max);
    let viscous = if nu > 0.0 { k_visc * h * h / nu } else { f64::INFINITY };
    let force = if a_max > 0.0 { 0.25 * (h / a_max).sqrt() } else { f64::INFINITY };
    [acoustic, viscous, force]
}

/// The advection step of dual-criteria time stepping: the largest dt whose displacement bound
/// dt (max|v| + max|a| dt) stays within `c_adv` h, and within the viscous limit k_visc h^2 / nu:
/// ```text
/// dt = min( 2 c_adv h / (v + sqrt(v^2 + 4 a c_adv h)),  k_visc h^2 / nu ).
/// ```
pub fn advection_step(c_adv: f64, k_visc: f64, h: f64, nu: f64, v_max: f64, a_max: f64) -> f64 {
    let reach = c_adv * h;
    let advection = 2.0 * reach / (v_max + (v_max * v_max + 4.0 * a_max * reach).sqrt());
    let viscous = if nu > 0.0 { k_visc * h * h / nu } else { f64::INFINITY };
    advection.min(viscous)
}

/// Derivative of the state: (u, v, du/dt, dv/dt, drho/dt) from the state and its rates.
#[inline(always)]
pub fn derivative(s: &State, rate: &[f64; 3]) -> State {
    [s[2], s[3], rate[0], rate[1], rate[2]]
}

/// s0 + c k, component-wise.
#[inline(always)]
pub fn axpy(s0: &State, c: f64, k: &State) -> State {
    [s0[0] + c * k[0], s0[1] + c * k[1], s0[2] + c * k[2], s0[3] + c * k[3], s0[4] + c * k[4]]
}

/// Classical RK4 weights of the stages, and where each stage's state sits (in units of dt).
pub const RK4_WEIGHTS: [f64; 4] = [1.0 / 6.0, 2.0 / 6.0, 2.0 / 6.0, 1.0 / 6.0];
pub const RK4_NODES: [f64; 4] = [0.0, 0.5, 0.5, 1.0];

/// The symplectic scheme's predictor: half a step with the rates at t^n.
#[inline(always)]
pub fn symplectic_predict(s0: &State, k0: &State, dt: f64) -> State {
    axpy(s0, 0.5 * dt, k0)
}

/// The symplectic scheme's corrector (as in DualSPHysics): velocity and density by the
/// midpoint rule, position by the trapezoid of the old and new velocities:
/// ```text
/// v^{n+1} = v^n + dt a^{n+1/2},  rho^{n+1} = rho^n + dt drho^{n+1/2},
/// r^{n+1} = r^n + dt (v^n + v^{n+1}) / 2.
/// ```
#[inline(always)]
pub fn symplectic_correct(s0: &State, k_half: &State, dt: f64) -> State {
    let u = s0[2] + dt * k_half[2];
    let v = s0[3] + dt * k_half[3];
    [s0[0] + 0.5 * dt * (s0[2] + u), s0[1] + 0.5 * dt * (s0[3] + v), u, v, s0[4] + dt * k_half[4]]
}

/// Stormer-Verlet (kick-drift-kick in the density): the first half-drift of position and
/// density, `r' = r^n + dt/2 v^n`, `rho' = rho^n + dt/2 Drho^n`.
#[inline(always)]
pub fn verlet_drift(s: &State, drho: f64, dt: f64) -> State {
    [s[0] + 0.5 * dt * s[2], s[1] + 0.5 * dt * s[3], s[2], s[3], s[4] + 0.5 * dt * drho]
}

/// Verlet's kick and second position half-drift from the half-drifted state:
/// `v^{n+1} = v^n + dt a(r', rho')`, `r^{n+1} = r' + dt/2 v^{n+1}`.
#[inline(always)]
pub fn verlet_kick(s: &State, a: [f64; 2], dt: f64) -> State {
    let (u, v) = (s[2] + dt * a[0], s[3] + dt * a[1]);
    [s[0] + 0.5 * dt * u, s[1] + 0.5 * dt * v, u, v, s[4]]
}

/// Verlet's second density half-drift, `rho^{n+1} = rho' + dt/2 Drho(r^{n+1}, rho', v^{n+1})`.
#[inline(always)]
pub fn verlet_density(s: &State, drho: f64, dt: f64) -> State {
    [s[0], s[1], s[2], s[3], s[4] + 0.5 * dt * drho]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates a harmonic oscillator x'' = -x with both schemes' update rules and checks
    /// their orders of accuracy (RK4: error drops ~16x per halving; symplectic: ~4x).
    #[test]
    fn orders_on_oscillator() {
        let rate = |s: &State| [-s[0], -s[1], 0.0];
        let run_rk4 = |dt: f64, n: usize| {
            let mut s: State = [1.0, 0.0, 0.0, 1.0, 0.0];
            for _ in 0..n {
                let s0 = s;
                let mut acc = [0.0; 5];
                let mut st = s0;
                for i in 0..4 {
                    let k = derivative(&st, &rate(&st));
                    acc = axpy(&acc, RK4_WEIGHTS[i], &k);
                    if i < 3 {
                        st = axpy(&s0, RK4_NODES[i + 1] * dt, &k);
                    }
                }
                s = axpy(&s0, dt, &acc);
            }
            s
        };
        let run_sym = |dt: f64, n: usize| {
            let mut s: State = [1.0, 0.0, 0.0, 1.0, 0.0];
            for _ in 0..n {
                let k0 = derivative(&s, &rate(&s));
                let half = symplectic_predict(&s, &k0, dt);
                let kh = derivative(&half, &rate(&half));
                s = symplectic_correct(&s, &kh, dt);
            }
            s
        };
        let t = 1.0f64;
        let err = |s: State| ((s[0] - t.cos()).powi(2) + (s[2] + t.sin()).powi(2)).sqrt();
        let (e1, e2) = (err(run_rk4(0.1, 10)), err(run_rk4(0.05, 20)));
        assert!(e1 / e2 > 14.0, "rk4 ratio {}", e1 / e2);
        let (e1, e2) = (err(run_sym(0.1, 10)), err(run_sym(0.05, 20)));
        assert!(e1 / e2 > 3.5, "symplectic ratio {}", e1 / e2);
    }

    /// The Verlet updates on the acoustic pair q' = p, p' = -q (q in the density's slot, p in
    /// the velocity's, as continuity and momentum couple them) and on x' = u: second order
    /// (error ratio 4.01 per halving), and, being symplectic, no growth of the amplitude over
    /// 10^5 steps at omega dt = 1.9, where the symplectic predictor-corrector's amplification
    /// |1 + i z - z^2 / 2| = 2.06 a step makes it blow up.
    #[test]
    fn verlet_is_second_order_and_neutral_to_omega_dt_2() {
        let run = |dt: f64, n: usize| {
            let mut s: State = [0.0, 0.0, 0.0, 1.0, 1.0];
            let mut drho = s[2];
            for _ in 0..n {
                let half = verlet_drift(&s, drho, dt);
                let kicked = verlet_kick(&half, [-half[4], 0.0], dt);
                drho = kicked[2];
                s = verlet_density(&kicked, drho, dt);
            }
            s
        };
        let t = 1.0f64;
        // q = cos t, p = -sin t; y = t (x' = u, u = 1 constant).
        let err =
            |s: State| ((s[4] - t.cos()).powi(2) + (s[2] + t.sin()).powi(2) + (s[1] - t).powi(2)).sqrt();
        let (e1, e2) = (err(run(0.1, 10)), err(run(0.05, 20)));
        assert!((3.8..4.2).contains(&(e1 / e2)), "verlet ratio {}", e1 / e2);
        let s = run(1.9, 100_000);
        // The invariant of the discrete map (a modified energy) bounds q and p.
        assert!(s[4].abs() < 4.0 && s[2].abs() < 4.0, "amplitude grew: q = {}, p = {}", s[4], s[2]);
    }

    #[test]
    fn step_limits() {
        let dt = time_step(0.25, 0.1, 0.01, 10.0, 0.0, 0.0, 0.0);
        assert!((dt - 0.00025).abs() < 1e-15);
        assert!(time_step(0.25, 0.1, 0.01, 10.0, 1.0, 0.0, 0.0) < dt);
        assert!((time_step(10.0, 0.1, 0.01, 1.0, 0.0, 0.0, 1e4) - 0.25 * 1e-3).abs() < 1e-12);
    }
}
