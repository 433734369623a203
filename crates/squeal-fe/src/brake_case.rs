//! The parametric brake case (a TOML file, every field optional with the
//! calibrated built-in defaults): disc and pad geometry, materials, meshes, the
//! 3 × 3 contact grid, the load nodes, the caliper abutment, the contact law,
//! damping and the Craig–Bampton sizes.
//!
//! Coordinates: the disc occupies r_i ≤ r ≤ r_o, 0 ≤ z ≤ h; the pad lies on the
//! disc's lower face, −t ≤ z ≤ 0, centred at θ = `centre_deg`. The pad normal
//! (+z) points towards the disc, as the model format requires; the disc turns
//! about +z, so the disc slides over the pad along +e_θ.

use serde::{Deserialize, Serialize};

use super::material::Material;

/// The whole case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BrakeCase {
    pub name: String,
    pub disc: Disc,
    pub pad: Pad,
    pub contact: ContactLaw,
    pub load: Load,
    pub damping: Rayleigh,
    pub mesh: MeshDensity,
}

/// The annular disc, clamped on its inner radius (the hub).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Disc {
    /// Clamp (hub) radius r_i \[m\].
    pub inner_radius: f64,
    /// Outer radius r_o \[m\].
    pub outer_radius: f64,
    /// Thickness h \[m\].
    pub thickness: f64,
    pub material: Material,
    /// Fixed-interface modes kept by Craig–Bampton.
    pub modes: usize,
}

/// The annular-sector pad (friction material) on the disc's lower face.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Pad {
    pub inner_radius: f64,
    pub outer_radius: f64,
    /// Arc \[deg\].
    pub arc_deg: f64,
    /// Angular position of the pad centre \[deg\].
    pub centre_deg: f64,
    /// Thickness t \[m\].
    pub thickness: f64,
    pub material: Material,
    /// Fractions of the radial and angular extents where the 3 × 3 contact nodes sit.
    pub contact_fractions: [f64; 3],
    /// Fractions of the radial and angular extents of the 2 × 2 loaded back-face nodes.
    pub load_fractions: [f64; 2],
    /// Caliper abutment: total in-plane stiffness per direction (radial, tangential)
    /// [N/m], spread over the back-face nodes.
    pub abutment_stiffness: f64,
    /// Fixed-interface modes kept by Craig–Bampton.
    pub modes: usize,
}

/// The contact law of eq. (3), the same at all nine contacts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactLaw {
    pub kl: f64,
    pub knl: f64,
    /// Default friction coefficient of the model.
    pub mu: f64,
}

/// The brake pressure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Load {
    /// Total normal force \[N\], shared equally by the four load nodes.
    pub total: f64,
}

/// Rayleigh damping D = αK + βM.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Rayleigh {
    pub alpha: f64,
    pub beta: f64,
}

/// Mesh densities. The pad and the disc under it have uniform grids of their own
/// that share the nine contact nodes; the disc is graded to about the same size
/// elsewhere.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeshDensity {
    /// Pad elements along the radius and along the arc (the contact and load
    /// fractions must fall on grid lines).
    pub pad_radial: usize,
    pub pad_tangential: usize,
    pub pad_thickness: usize,
    pub disc_thickness: usize,
    /// Disc elements under the pad along the radius and the arc (the contact
    /// fractions must fall on their grid lines; the disc grid is graded to the
    /// same radial size elsewhere).
    pub disc_radial_under_pad: usize,
    pub disc_tangential_under_pad: usize,
    /// Disc elements around the circumference outside the pad arc have the disc's
    /// angular element size under the pad times this factor (1 = same size).
    pub disc_angular_coarsening: f64,
}

impl Default for BrakeCase {
    fn default() -> Self {
        BrakeCase {
            name: "brake".into(),
            disc: Disc::default(),
            pad: Pad::default(),
            contact: ContactLaw::default(),
            load: Load::default(),
            damping: Rayleigh::default(),
            mesh: MeshDensity::default(),
        }
    }
}

impl Default for Disc {
    fn default() -> Self {
        Disc {
            inner_radius: 0.043,
            outer_radius: 0.14,
            thickness: 0.011,
            material: Material {
                young: 125e9,
                poisson: 0.3,
                density: 7200.0,
            },
            modes: 50,
        }
    }
}

impl Default for Pad {
    fn default() -> Self {
        Pad {
            inner_radius: 0.09,
            outer_radius: 0.135,
            arc_deg: 45.0,
            centre_deg: 0.0,
            thickness: 0.006,
            material: Material {
                young: 2e9,
                poisson: 0.1,
                density: 2500.0,
            },
            contact_fractions: [1.0 / 6.0, 0.5, 5.0 / 6.0],
            load_fractions: [1.0 / 3.0, 2.0 / 3.0],
            abutment_stiffness: 5.5e6,
            modes: 50,
        }
    }
}

impl Default for ContactLaw {
    fn default() -> Self {
        ContactLaw {
            kl: 1.8e5,
            knl: 5e9,
            mu: 0.3,
        }
    }
}

impl Default for Load {
    fn default() -> Self {
        Load { total: 7000.0 }
    }
}

impl Default for Rayleigh {
    /// α is the paper's Table 1 value; β = 16 1/s is 2.6 times its 6.1 1/s.
    /// Mass-proportional damping adds β/2 to every mode's decay rate, so the
    /// change is a uniform 5 1/s. With the paper's β our brake's two-mode
    /// torus was only marginally stable against a third line near 1250 Hz:
    /// integrations from it stayed or left depending on the time step (at
    /// μ = 0.29 a 7.8 % line at 128 steps per period, none at 96; at 0.31 it
    /// stayed at 72 and left at 96), so no comparison with time integration
    /// could be trusted. With β = 16 the torus is a robust attractor, and the
    /// Hopf points move closer to the paper's (0.232 and 0.253, against 0.26
    /// and 0.28; docs/fe-model.md, "Damping").
    fn default() -> Self {
        Rayleigh {
            alpha: 1.6e-7,
            beta: 16.0,
        }
    }
}

impl Default for MeshDensity {
    fn default() -> Self {
        MeshDensity {
            pad_radial: 6,
            pad_tangential: 6,
            pad_thickness: 2,
            disc_thickness: 2,
            disc_radial_under_pad: 6,
            disc_tangential_under_pad: 6,
            disc_angular_coarsening: 1.0,
        }
    }
}

/// A problem with a case: the field (dotted path) and what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct CaseError {
    pub field: String,
    pub message: String,
}

fn err(field: &str, message: impl Into<String>) -> CaseError {
    CaseError {
        field: field.into(),
        message: message.into(),
    }
}

impl BrakeCase {
    /// Parses a case from TOML text, applies `KEY=VALUE` overrides (dotted paths,
    /// e.g. `disc.thickness=0.012`) and validates it.
    pub fn parse(text: &str, overrides: &[String]) -> Result<BrakeCase, CaseError> {
        let user: toml::Table = toml::from_str(text).map_err(|e| err("(syntax)", e.to_string()))?;
        // Every field is optional: the user's tables are merged over the defaults
        // (so that e.g. `[disc.material] young = 1.3e11` keeps the other fields).
        let defaults =
            toml::Table::try_from(BrakeCase::default()).map_err(|e| err("(case)", e.to_string()))?;
        let mut value = defaults.clone();
        merge(&mut value, user);
        for kv in overrides {
            let (k, v) = kv
                .split_once('=')
                .ok_or_else(|| err(kv, "expected KEY=VALUE, e.g. disc.thickness=0.012"))?;
            let parsed: toml::Value = toml::from_str::<toml::Table>(&format!("x = {}", v.trim()))
                .map_err(|_| err(k, format!("`{v}` is not a TOML value")))?
                .remove("x")
                .ok_or_else(|| err(k, "empty value"))?;
            set_path(&mut value, &defaults, k.trim(), parsed)?;
        }
        // Deserialize from text so that a type error carries a span, from which the
        // dotted field name is recovered.
        let merged = toml::to_string(&value).map_err(|e| err("(case)", e.to_string()))?;
        let case: BrakeCase = toml::from_str(&merged).map_err(|e: toml::de::Error| {
            let field = e
                .span()
                .map_or_else(|| "(case)".to_string(), |sp| field_at(&merged, sp.start));
            err(&field, e.message().to_string())
        })?;
        case.validate()?;
        Ok(case)
    }

    /// The case as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Checks the physical and meshing constraints, naming the field at fault.
    pub fn validate(&self) -> Result<(), CaseError> {
        let pos = |f: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(err(f, format!("{v} must be a positive number")))
            }
        };
        let d = &self.disc;
        let p = &self.pad;
        pos("disc.inner_radius", d.inner_radius)?;
        pos("disc.outer_radius", d.outer_radius)?;
        pos("disc.thickness", d.thickness)?;
        pos("pad.inner_radius", p.inner_radius)?;
        pos("pad.outer_radius", p.outer_radius)?;
        pos("pad.arc_deg", p.arc_deg)?;
        pos("pad.thickness", p.thickness)?;
        pos("contact.kl", self.contact.kl)?;
        pos("load.total", self.load.total)?;
        pos("mesh.disc_angular_coarsening", self.mesh.disc_angular_coarsening)?;
        if d.outer_radius <= d.inner_radius {
            return Err(err("disc.outer_radius", "must exceed disc.inner_radius"));
        }
        if p.outer_radius <= p.inner_radius {
            return Err(err("pad.outer_radius", "must exceed pad.inner_radius"));
        }
        if p.inner_radius < d.inner_radius {
            return Err(err(
                "pad.inner_radius",
                "the pad must lie on the disc, outside its clamp radius",
            ));
        }
        if p.outer_radius > d.outer_radius {
            return Err(err(
                "pad.outer_radius",
                "the pad must lie on the disc, inside its outer radius",
            ));
        }
        if p.arc_deg >= 180.0 {
            return Err(err("pad.arc_deg", "must be below 180"));
        }
        if !p.centre_deg.is_finite() {
            return Err(err("pad.centre_deg", "must be finite"));
        }
        for (f, m) in [("disc.material", &d.material), ("pad.material", &p.material)] {
            m.check().map_err(|e| err(f, e.to_string()))?;
        }
        for (f, v) in [
            ("contact.knl", self.contact.knl),
            ("contact.mu", self.contact.mu),
            ("pad.abutment_stiffness", p.abutment_stiffness),
            ("damping.alpha", self.damping.alpha),
            ("damping.beta", self.damping.beta),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(err(f, format!("{v} must be a non-negative number")));
            }
        }
        let m = &self.mesh;
        for (f, v) in [
            ("mesh.pad_radial", m.pad_radial),
            ("mesh.pad_tangential", m.pad_tangential),
            ("mesh.pad_thickness", m.pad_thickness),
            ("mesh.disc_thickness", m.disc_thickness),
            ("mesh.disc_radial_under_pad", m.disc_radial_under_pad),
            ("mesh.disc_tangential_under_pad", m.disc_tangential_under_pad),
        ] {
            if v == 0 || v > 200 {
                return Err(err(f, format!("{v} elements: use 1 to 200")));
            }
        }
        for (f, fr) in [
            ("pad.contact_fractions", &p.contact_fractions[..]),
            ("pad.load_fractions", &p.load_fractions[..]),
        ] {
            let mut grids = vec![
                ("mesh.pad_radial", m.pad_radial),
                ("mesh.pad_tangential", m.pad_tangential),
            ];
            if f == "pad.contact_fractions" {
                // The disc's grid under the pad must carry the contact nodes too.
                grids.push(("mesh.disc_radial_under_pad", m.disc_radial_under_pad));
                grids.push(("mesh.disc_tangential_under_pad", m.disc_tangential_under_pad));
            }
            for (field, n) in grids {
                for &x in fr {
                    let g = x * n as f64;
                    if !(x > 0.0 && x < 1.0) || (g - g.round()).abs() > 1e-9 {
                        return Err(err(
                            f,
                            format!("fraction {x} is not on a grid line of {n} elements ({field}): use multiples of 1/{n}"),
                        ));
                    }
                }
            }
            if fr.windows(2).any(|w| w[1] <= w[0]) {
                return Err(err(f, "fractions must increase"));
            }
        }
        if d.modes == 0 || p.modes == 0 {
            return Err(err(
                "disc.modes",
                "keep at least one fixed-interface mode per component",
            ));
        }
        Ok(())
    }
}

/// Sets `path` (dotted) in a TOML table, creating intermediate tables; the key
/// must exist in `defaults` (the default case) so that a typo is reported.
fn set_path(
    table: &mut toml::Table,
    defaults: &toml::Table,
    path: &str,
    value: toml::Value,
) -> Result<(), CaseError> {
    let keys: Vec<&str> = path.split('.').collect();
    let mut probe = defaults;
    for (i, k) in keys.iter().enumerate() {
        match probe.get(*k) {
            Some(toml::Value::Table(t)) if i + 1 < keys.len() => probe = t,
            Some(_) if i + 1 == keys.len() => {}
            _ => {
                return Err(err(
                    path,
                    "no such parameter in a brake case (see `squeal model case`)",
                ))
            }
        }
    }
    let mut t = table;
    for k in &keys[..keys.len() - 1] {
        t = t
            .entry(k.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| err(path, format!("`{k}` is not a table")))?;
    }
    // Integers given where floats are expected are accepted as floats.
    let default_is_float = matches!(lookup(defaults, &keys), Some(toml::Value::Float(_)));
    let value = match value {
        toml::Value::Integer(i) if default_is_float => toml::Value::Float(i as f64),
        v => v,
    };
    t.insert(keys[keys.len() - 1].to_string(), value);
    Ok(())
}

/// The dotted key of the `key = value` line holding byte `pos` of a TOML text.
fn field_at(text: &str, pos: usize) -> String {
    let mut table = String::new();
    let mut start = 0;
    for line in text.split_inclusive('\n') {
        let t = line.trim();
        if t.starts_with('[') {
            table = t.trim_matches(|c| c == '[' || c == ']').to_string();
        }
        if pos < start + line.len() {
            let key = t.split('=').next().unwrap_or("").trim();
            return if t.starts_with('[') || key.is_empty() {
                table
            } else if table.is_empty() {
                key.to_string()
            } else {
                format!("{table}.{key}")
            };
        }
        start += line.len();
    }
    table
}

/// Deep merge of `over` into `base` (tables merged key by key, values replaced).
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

fn lookup<'a>(t: &'a toml::Table, keys: &[&str]) -> Option<&'a toml::Value> {
    let mut v = t.get(keys[0])?;
    for k in &keys[1..] {
        v = v.as_table()?.get(*k)?;
    }
    Some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_round_trips_and_overrides_apply() {
        let c = BrakeCase::default();
        c.validate().unwrap();
        let back = BrakeCase::parse(&c.to_toml(), &[]).unwrap();
        assert_eq!(back, c);
        let o = BrakeCase::parse(
            "",
            &[
                "disc.thickness=0.012".into(),
                "pad.modes=40".into(),
                "load.total=7000".into(),
            ],
        )
        .unwrap();
        assert_eq!(o.disc.thickness, 0.012);
        assert_eq!(o.pad.modes, 40);
        assert_eq!(o.load.total, 7000.0);
    }

    #[test]
    fn errors_name_the_field() {
        let e = BrakeCase::parse("", &["disc.thicknes=0.01".into()]).unwrap_err();
        assert_eq!(e.field, "disc.thicknes");
        let e = BrakeCase::parse("[pad]\nthickness = -1.0\n", &[]).unwrap_err();
        assert_eq!(e.field, "pad.thickness");
        let e = BrakeCase::parse("", &["pad.contact_fractions=[0.2, 0.5, 0.8]".into()]).unwrap_err();
        assert_eq!(e.field, "pad.contact_fractions");
        let e = BrakeCase::parse("[disc]\nouter_radius = 0.04\n", &[]).unwrap_err();
        assert_eq!(e.field, "disc.outer_radius");
        let e = BrakeCase::parse("[disc]\nouter_radius = 0.1\n", &[]).unwrap_err();
        assert_eq!(e.field, "pad.outer_radius");
        let e = BrakeCase::parse("", &["mesh.disc_radial_under_pad=4".into()]).unwrap_err();
        assert_eq!(e.field, "pad.contact_fractions");
        assert!(e.message.contains("mesh.disc_radial_under_pad"), "{e}");
        let e = BrakeCase::parse("[disc]\nwidth = 1.0\n", &[]).unwrap_err();
        assert!(e.message.contains("width"), "{e}");
    }
}
