//! The Wendland C2 kernel in two dimensions.
//!
//! ```text
//! W(r, h) = 7 / (4 pi h^2) (1 - q/2)^4 (2q + 1),   q = r / h < 2,   else 0.
//! ```
//!
//! Its gradient is radial, grad_a W_ab = r_ab F(r) with
//! ```text
//! F(r) = (dW/dr) / r = -5 * 7 / (4 pi h^4) (1 - q/2)^3,
//! ```
//! which has no 1/r singularity, so the solver works with F and never divides by r.

use std::f64::consts::PI;

/// Wendland C2 kernel of smoothing length `h` (support radius 2h).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct Kernel {
    h: f64,
    inv_h: f64,
    norm: f64,
    grad_norm: f64,
}

impl Kernel {
    pub fn new(h: f64) -> Self {
        let norm = 7.0 / (4.0 * PI * h * h);
        Kernel { h, inv_h: 1.0 / h, norm, grad_norm: -5.0 * norm / (h * h) }
    }

    /// Smoothing length h (m).
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Support radius 2h (m).
    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// W(r).
    #[inline(always)]
    pub fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        let t2 = t * t;
        self.norm * t2 * t2 * (2.0 * q + 1.0)
    }

    /// F(r) such that grad_a W_ab = r_ab F(r); F <= 0.
    #[inline(always)]
    pub fn grad_factor(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        self.grad_norm * t * t * t
    }

    /// W(r) and F(r) together (they share q and 1 - q/2).
    #[inline(always)]
    pub fn w_and_grad(&self, r: f64) -> (f64, f64) {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return (0.0, 0.0);
        }
        let t = 1.0 - 0.5 * q;
        let t3 = t * t * t;
        (self.norm * t3 * t * (2.0 * q + 1.0), self.grad_norm * t3)
    }

    /// The Shepard sum dx^2 sum_b W(|r_ab|) over a square lattice of spacing `dx`, the point
    /// itself included: the value a particle with a full, undisturbed support sees (1.009 at
    /// h/dx = 1.33, where the continuum gives 1).
    pub fn lattice_shepard(&self, dx: f64) -> f64 {
        let n = (self.support() / dx).ceil() as i64;
        let mut s = 0.0;
        for i in -n..=n {
            for j in -n..=n {
                s += self.w(dx * ((i * i + j * j) as f64).sqrt());
            }
        }
        s * dx * dx
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kernel integrates to one over the plane: 2 pi int_0^2h W(r) r dr = 1.
    #[test]
    fn normalised() {
        let k = Kernel::new(0.37);
        let n = 20_000;
        let dr = k.support() / n as f64;
        let s: f64 = (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                2.0 * PI * k.w(r) * r * dr
            })
            .sum();
        assert!((s - 1.0).abs() < 1e-8, "integral {s}");
    }

    /// F(r) r equals a central difference of W.
    #[test]
    fn gradient_matches_difference() {
        let k = Kernel::new(0.5);
        for i in 1..40 {
            let r = i as f64 * 0.025;
            let e = 1e-6;
            let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
            let an = k.grad_factor(r) * r;
            assert!((fd - an).abs() < 1e-6 * k.w(0.0) / k.h(), "r {r}: {fd} vs {an}");
            let (w, f) = k.w_and_grad(r);
            assert!((w - k.w(r)).abs() <= 1e-14 * k.w(0.0));
            assert!((f - k.grad_factor(r)).abs() <= 1e-14 * k.grad_factor(0.0).abs());
        }
        assert_eq!(k.w(1.0), 0.0);
        assert_eq!(k.grad_factor(1.2), 0.0);
    }

    /// On a lattice, the particle sum of W times dx^2 is close to one (partition of unity).
    #[test]
    fn lattice_sum_near_one() {
        for hdx in [1.33, 1.5, 2.0] {
            let k = Kernel::new(hdx);
            let mut s = 0.0;
            for i in -5..=5 {
                for j in -5..=5 {
                    let r = ((i * i + j * j) as f64).sqrt();
                    s += k.w(r);
                }
            }
            assert!((s - 1.0).abs() < 0.01, "h/dx {hdx}: {s}");
            assert!((k.lattice_shepard(1.0) - s).abs() < 1e-12);
        }
        // Scale-free: the same at any dx for the same h/dx.
        let (a, b) = (Kernel::new(1.33).lattice_shepard(1.0), Kernel::new(0.00665).lattice_shepard(0.005));
        assert!((a - b).abs() < 1e-12 && (a - 1.00896).abs() < 1e-4, "{a} {b}");
    }
}
