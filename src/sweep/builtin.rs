//! The built-in studies: what `jetsph study SCENE` sweeps when given neither `--dx` nor
//! `--vary`. Sized to finish in minutes on two cores. To add one: the scene's error measure in
//! diagnostics::reference, then one entry here.

/// A study's sweep.
#[derive(Debug, Clone, Copy)]
pub struct BuiltinStudy {
    pub scene: &'static str,
    /// Spacings (m).
    pub dx: &'static [f64],
    /// `KEY=V1,V2,...`, as given to `--vary`.
    pub vary: &'static [&'static str],
    /// Shorter run than the scene's, where that keeps the measure meaningful.
    pub t_end: Option<f64>,
}

pub const BUILTIN_STUDIES: &[BuiltinStudy] = &[
    // 25, 50 and 100 particles across the box; the kernel size and the shifting's strength at
    // each (the integrators and step sizes: the README's second Taylor-Green sweep).
    BuiltinStudy {
        scene: "taylor-green",
        dx: &[0.04, 0.02, 0.01],
        vary: &["resolution.h_over_dx=1.33,1.5,2.0", "physics.shifting_strength=1,6,12,24"],
        t_end: None,
    },
    // 10, 20 and 40 particles across the channel.
    BuiltinStudy {
        scene: "poiseuille",
        dx: &[0.0001, 0.00005, 0.000025],
        vary: &["resolution.h_over_dx=1.33,1.5,2.0", "time.integrator=symplectic,rk4"],
        t_end: None,
    },
    // 10, 20 and 40 particles over the depth; the three density-diffusion forms.
    BuiltinStudy {
        scene: "hydrostatic",
        dx: &[0.05, 0.025, 0.0125],
        vary: &["physics.density_diffusion=antuono,molteni,none"],
        t_end: None,
    },
    // 5, 10 and 20 particles over the depth, five flow-through times.
    BuiltinStudy {
        scene: "open-channel",
        dx: &[0.02, 0.01, 0.005],
        vary: &["resolution.h_over_dx=1.33,1.5"],
        t_end: Some(5.0),
    },
    // 4, 5 and 6 particles across the slot b (the nozzle needs 4), in the 20 b x 12 b box of
    // the measure, to t = 8 s (the momentum flux averaged over 6-8 s).
    BuiltinStudy {
        scene: "free-jet",
        dx: &[0.005, 0.004, 0.02 / 6.0],
        vary: &["resolution.h_over_dx=1.33,1.5"],
        t_end: Some(8.0),
    },
    // 4 and 5 particles across the slot, both integrators at their default steps, to t = 2.6 s
    // (the momentum flux averaged over 1.4-2.6 s).
    BuiltinStudy {
        scene: "tank-bottom-jet",
        dx: &[0.005, 0.004],
        vary: &["time.integrator=symplectic,verlet"],
        t_end: Some(2.6),
    },
    // a / 20, a / 40 (the default), a / 80, over the collapse to the far wall.
    BuiltinStudy { scene: "dam-break", dx: &[0.0125, 0.00625, 0.003125], vary: &[], t_end: None },
];

/// The built-in study of `scene`.
pub fn builtin_study(scene: &str) -> Option<&'static BuiltinStudy> {
    BUILTIN_STUDIES.iter().find(|s| s.scene == scene)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::reference;
    use crate::sweep::plan::{self, Spacings, Vary};

    /// Every built-in study names a scene with an error measure and plans without error
    /// (each of its runs loads and validates).
    #[test]
    fn every_builtin_study_plans() {
        for b in BUILTIN_STUDIES {
            let base = crate::scene::load(b.scene, &[]).unwrap().scene;
            let r = reference::reference(&base.name).unwrap_or_else(|| panic!("{}: no reference", b.scene));
            let vary: Vec<Vary> = b.vary.iter().map(|v| Vary::parse(v).unwrap()).collect();
            let fixed: Vec<String> = r.fixed.iter().map(|s| s.to_string()).collect();
            let sp = Some(Spacings { dx: b.dx, resize: r.resize });
            let runs = plan::plan(b.scene, &base, &fixed, false, sp, &vary, b.t_end).unwrap();
            let n: usize = b.dx.len() * vary.iter().map(|v| v.values.len()).product::<usize>();
            assert_eq!(runs.len(), n, "{}", b.scene);
        }
    }
}
