//! A sweep's plan: the cartesian product of the dx list (a study's) and each
//! `--vary KEY=V1,V2,...`, each point a list of named settings and the scene overrides that
//! realise it.

use crate::scene::{self, Scene};

/// One varied setting and its values, from `--vary KEY=V1,V2,...`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// A dotted scene field, as for `--set`.
    pub key: String,
    pub values: Vec<String>,
}

impl Vary {
    /// Parses `KEY=V1,V2,...`; commas inside brackets, braces or quotes belong to a value, so
    /// `fluid.gravity=[0.0,-9.81],[0.0,-4.9]` has two values.
    pub fn parse(arg: &str) -> Result<Vary, String> {
        let (key, list) = arg
            .split_once('=')
            .ok_or_else(|| format!("--vary {arg}: missing '=': expected --vary KEY=V1,V2,..."))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(format!("--vary {arg}: empty KEY: expected --vary KEY=V1,V2,..."));
        }
        let mut values = split_values(list);
        if values.iter().any(String::is_empty) {
            return Err(format!("--vary {arg}: an empty value: expected --vary KEY=V1,V2,..."));
        }
        if let [one] = values.as_slice()
            && one.matches(':').count() == 2
            && !one.starts_with(['[', '{', '"', '\''])
        {
            values = range(one).map_err(|e| format!("--vary {arg}: {e}"))?;
        }
        Ok(Vary { key: key.to_string(), values })
    }
}

/// `FROM:TO:N`: N values evenly spaced from FROM to TO, both included (N at least 2).
fn range(spec: &str) -> Result<Vec<String>, String> {
    let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
    let num = |s: &str| s.parse::<f64>().ok().filter(|v| v.is_finite());
    let (Some(a), Some(b)) = (num(parts[0]), num(parts[1])) else {
        return Err(format!("range `{spec}`: FROM and TO must be numbers (FROM:TO:N)"));
    };
    let n: usize = parts[2]
        .parse()
        .map_err(|_| format!("range `{spec}`: N must be a whole number of values (FROM:TO:N)"))?;
    if n < 2 {
        return Err(format!("range `{spec}`: {n} value(s); a range needs at least 2 (FROM:TO:N)"));
    }
    Ok((0..n)
        .map(|k| {
            let v = if k == n - 1 { b } else { a + (b - a) * k as f64 / (n - 1) as f64 };
            format!("{v:?}")
        })
        .collect())
}

/// Splits at top-level commas (not inside [], {} or quotes), trimming each part.
fn split_values(list: &str) -> Vec<String> {
    let (mut parts, mut cur, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, None);
    for c in list.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                parts.push(cur.trim().to_string());
                cur.clear();
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    parts.push(cur.trim().to_string());
    parts
}

/// One run of a sweep: its settings (column, value) in column order, and its scene.
#[derive(Debug, Clone)]
pub struct PlannedRun {
    /// [`setting_columns`]; empty value: the scene's own.
    pub settings: Vec<(String, String)>,
    pub scene: Scene,
}

/// What is swept besides the `--vary` fields: a study's spacings, with the overrides that set
/// each (and the geometry that must follow it).
#[derive(Clone, Copy)]
pub struct Spacings<'a> {
    pub dx: &'a [f64],
    pub resize: fn(&Scene, f64) -> Vec<String>,
}

/// The setting columns, in order: `scene`, `set` (a sweep's fixed overrides, where it has
/// them), `t_end`, `dx` (a study's), then each varied key.
pub fn setting_columns(with_set: bool, with_dx: bool, vary: &[Vary]) -> Vec<String> {
    let mut cols = vec!["scene".to_string()];
    if with_set {
        cols.push("set".into());
    }
    cols.push("t_end".into());
    if with_dx {
        cols.push("dx".into());
    }
    cols.extend(vary.iter().map(|v| v.key.clone()));
    cols
}

/// Every combination of the spacings (none: the scene's own) and the `vary` values, each
/// loaded from `case` with `fixed` then the point's overrides and validated, so a bad value
/// fails before any run starts. The first error is returned as one line naming the field.
/// `set_column` names the `fixed` overrides in a `set` column (a sweep's, part of its runs'
/// identity); a study's fixed overrides belong to its measure and are not listed.
pub fn plan(
    case: &str,
    base: &Scene,
    fixed: &[String],
    set_column: bool,
    spacings: Option<Spacings>,
    vary: &[Vary],
    t_end: Option<f64>,
) -> Result<Vec<PlannedRun>, String> {
    let dxs: Vec<Option<f64>> = match spacings {
        Some(sp) if !sp.dx.is_empty() => sp.dx.iter().map(|&d| Some(d)).collect(),
        _ => vec![None],
    };
    let mut combos: Vec<Vec<(usize, usize)>> = vec![vec![]];
    for (k, v) in vary.iter().enumerate() {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                (0..v.values.len()).map(move |j| {
                    let mut c = c.clone();
                    c.push((k, j));
                    c
                })
            })
            .collect();
    }
    let t_col = t_end.map_or_else(String::new, |t| format!("{t:?}"));
    let mut runs = Vec::with_capacity(dxs.len() * combos.len());
    for d in &dxs {
        if let Some(d) = d
            && !(d.is_finite() && *d > 0.0)
        {
            return Err(format!("--dx: {d} is not a positive spacing in metres"));
        }
        for combo in &combos {
            let mut set: Vec<String> = fixed.to_vec();
            if let (Some(d), Some(sp)) = (d, spacings) {
                set.extend((sp.resize)(base, *d));
            }
            let mut settings = vec![("scene".to_string(), base.name.clone())];
            if set_column {
                settings.push(("set".into(), fixed.join(" ")));
            }
            settings.push(("t_end".into(), t_col.clone()));
            if spacings.is_some() {
                settings.push(("dx".into(), d.map_or_else(String::new, |d| format!("{d:?}"))));
            }
            for &(k, j) in combo {
                let (key, value) = (&vary[k].key, &vary[k].values[j]);
                set.push(format!("{key}={value}"));
                settings.push((key.clone(), value.clone()));
            }
            if let Some(t) = t_end {
                set.push(format!("time.t_end={t:?}"));
            }
            let loaded = scene::load(case, &set).map_err(|e| e.to_string())?;
            runs.push(PlannedRun { settings, scene: loaded.scene });
        }
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_split_at_top_level_commas() {
        let v = Vary::parse("fluid.gravity=[0.0, -9.81],[0.0,-4.9]").unwrap();
        assert_eq!(v.key, "fluid.gravity");
        assert_eq!(v.values, vec!["[0.0, -9.81]", "[0.0,-4.9]"]);
        assert_eq!(Vary::parse("time.integrator=rk4, symplectic").unwrap().values, vec!["rk4", "symplectic"]);
        assert!(Vary::parse("time.integrator").unwrap_err().contains("missing '='"));
        assert!(Vary::parse("a=1,,2").unwrap_err().contains("empty value"));
    }

    /// `FROM:TO:N` is N values, both ends included; fewer than two, or words, are refused.
    #[test]
    fn ranges_expand_to_evenly_spaced_values() {
        assert_eq!(Vary::parse("jet.velocity=0.5:2.0:4").unwrap().values, vec!["0.5", "1.0", "1.5", "2.0"]);
        assert_eq!(Vary::parse("jet.position=-0.1:0.1:3").unwrap().values, vec!["-0.1", "0.0", "0.1"]);
        assert!(Vary::parse("jet.velocity=0.5:2.0:1").unwrap_err().contains("at least 2"));
        assert!(Vary::parse("jet.velocity=a:2.0:3").unwrap_err().contains("must be numbers"));
        assert!(Vary::parse("jet.velocity=0.5:2.0:x").unwrap_err().contains("whole number"));
    }

    #[test]
    fn plan_is_the_cartesian_product_and_validates_each_point() {
        let base = scene::load("hydrostatic", &[]).unwrap().scene;
        let r = crate::diagnostics::reference::reference("hydrostatic").unwrap();
        let vary = [
            Vary::parse("resolution.h_over_dx=1.33,1.5").unwrap(),
            Vary::parse("time.integrator=symplectic,rk4").unwrap(),
        ];
        let fixed: Vec<String> = r.fixed.iter().map(|s| s.to_string()).collect();
        let sp = Some(Spacings { dx: &[0.05, 0.025], resize: r.resize });
        let runs = plan("hydrostatic", &base, &fixed, false, sp, &vary, Some(0.1)).unwrap();
        assert_eq!(runs.len(), 8);
        assert_eq!(runs[7].scene.resolution.dx, 0.025);
        assert_eq!(runs[7].scene.resolution.h_over_dx, 1.5);
        assert_eq!(runs[7].scene.time.integrator, crate::scene::Integrator::Rk4);
        assert_eq!(runs[7].scene.time.t_end, 0.1);
        let cols: Vec<&str> = runs[0].settings.iter().map(|s| s.0.as_str()).collect();
        assert_eq!(cols, setting_columns(false, true, &vary));
        let bad = [Vary::parse("time.integrator=euler").unwrap()];
        let e = plan("hydrostatic", &base, &fixed, false, None, &bad, None).unwrap_err();
        assert!(e.contains("time.integrator"), "{e}");
    }
}
