//! The FE part (paper §2, SPEC §3): parametric disc and pad, structured meshes of
//! 20-node hexahedra, sparse assembly, a sparse eigensolver, Craig–Bampton
//! reduction per component and the coupled reduced brake model.

pub mod assembly;
pub mod brake;
pub mod brake_case;
pub mod craig_bampton;
pub mod hex20;
pub mod material;
pub mod mesh;
pub mod quadratic_eigen;
pub mod sparse_eigen;
pub mod vtk;
