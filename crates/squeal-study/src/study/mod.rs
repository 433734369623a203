//! The paper's §5 study of one brake, end to end ([`run_study`]): the
//! model, the CEA over μ, the GCHBM sweep, three cases by GCHBM and by time
//! integration ([`cases`], like the paper's Table 3) with their agreement
//! ([`agreement`]), the harmonic-number study, and the page that sets ours
//! beside the paper's numbers ([`paper`], [`report`]). Its steps are typed
//! requests with records, so that an interrupted study resumes
//! ([`steps`]); `study.json` is a [`StudyFile`].

pub mod agreement;
pub mod cases;
pub mod files;
pub mod layout;
pub mod paper;
pub mod report;
pub mod run;
pub mod steps;

pub use agreement::{Agreement, FromSolution};
pub use cases::{choose_cases, CaseChoice, SweepPoint};
pub use files::StudyFile;
pub use report::summary_text;
pub use run::{run_study, StudyError, StudySettings, StudySource};
pub use steps::{StepRecord, StepRequest, StepStatus};
