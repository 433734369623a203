//! Figures and tables: a small figure layer over plotters ([`plot`]) and the
//! paper's figures built on it ([`coalescence`]: Fig. 2; [`steady_state`]:
//! limit cycles, Fig. 17, and Floquet multipliers).

pub mod coalescence;
pub mod html;
pub mod plot;
pub mod spectra;
pub mod steady_state;
pub mod study;
