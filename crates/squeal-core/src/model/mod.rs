//! The reduced model: mass, damping and stiffness matrices, the static load,
//! the friction coefficient and the contact elements of eqs. (2)–(3)
//! (docs/model-format.md).
//!
//! This is the only thing the numerical parts see. It is read from and written to
//! the interchange format (TOML + Matrix Market) by [`format`](mod@format), checked by
//! [`checks`], and the lumped test models live in [`examples`].

pub mod checks;
pub mod error;
pub mod examples;
pub mod format;
pub mod import;
pub mod matrix;
pub mod references;
pub use squeal_import::matrix_market;

pub use error::ModelError;
pub use matrix::Matrix;
pub use squeal_import::DofLabel;

use faer::Mat;

pub use crate::nonlinear::contact::Contact;
use crate::nonlinear::contact::ContactElement;
use crate::nonlinear::NonlinearForces;

/// How the damping matrix is given.
#[derive(Clone, Debug, PartialEq)]
pub enum Damping {
    /// An explicit damping matrix D.
    Matrix(Matrix),
    /// Rayleigh damping D = alpha·K + beta·M (alpha in s, beta in 1/s).
    Rayleigh { alpha: f64, beta: f64 },
}

/// The reduced model of eq. (1): M ü + D u̇ + K u + F_nl(u) = F_out.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub name: String,
    pub mass: Matrix,
    pub stiffness: Matrix,
    pub damping: Damping,
    /// Static external force F_out as (dof, value) pairs.
    pub load: Vec<(usize, f64)>,
    /// Default friction coefficient μ (every command can override it).
    pub mu: f64,
    pub contacts: Vec<Contact>,
    /// Dofs kept by the condensation of §4.4; `None` = every contact dof.
    pub nonlinear_dofs: Option<Vec<usize>>,
    /// The (node, direction) label of every dof, when the matrix files give them.
    pub labels: Option<Vec<DofLabel>>,
}

impl Model {
    /// Reads a model file (TOML and the matrix files it names; docs/model-format.md).
    pub fn read(path: impl AsRef<std::path::Path>) -> Result<Model, ModelError> {
        format::read_model(path.as_ref())
    }

    /// Writes the model in canonical form into `dir` as `STEM.toml` and its
    /// Matrix Market files.
    pub fn write(
        &self,
        dir: impl AsRef<std::path::Path>,
        stem: &str,
    ) -> std::io::Result<format::WrittenModel> {
        format::write_model(self, dir.as_ref(), stem)
    }

    /// Number of dofs.
    pub fn dofs(&self) -> usize {
        self.mass.nrows()
    }

    /// The damping matrix D (Rayleigh damping evaluated), dense.
    pub fn damping_matrix(&self) -> Mat<f64> {
        self.damping_sparse().to_dense()
    }

    /// The damping matrix D (Rayleigh damping evaluated), sparse.
    pub fn damping_sparse(&self) -> Matrix {
        match &self.damping {
            Damping::Matrix(d) => d.clone(),
            Damping::Rayleigh { alpha, beta } => self.stiffness.combine(*alpha, &self.mass, *beta),
        }
    }

    /// The static load F_out as a dense vector.
    pub fn load_vector(&self) -> Vec<f64> {
        let mut f = vec![0.0; self.dofs()];
        for &(d, v) in &self.load {
            f[d] += v;
        }
        f
    }

    /// The dofs kept by condensation: the `[nonlinear]` list, or every contact dof
    /// (sorted, unique).
    pub fn nonlinear_dof_list(&self) -> Vec<usize> {
        let mut d = match &self.nonlinear_dofs {
            Some(d) => d.clone(),
            None => self.contacts.iter().flat_map(|c| c.dofs()).collect(),
        };
        d.sort_unstable();
        d.dedup();
        d
    }

    /// The nonlinear forces F_nl of the contact elements at friction coefficient `mu`.
    pub fn nonlinear_forces(&self, mu: f64) -> NonlinearForces {
        let mut f = NonlinearForces::new(self.dofs());
        for c in &self.contacts {
            f.push(Box::new(ContactElement::new(c, mu)));
        }
        f
    }
}
