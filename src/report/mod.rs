//! Figures and tables: a small figure layer over plotters ([`plot`]) and the
//! paper's figures built on it ([`coalescence`]: Fig. 2).

pub mod coalescence;
pub mod plot;
pub mod spectra;
