//! `squeal._squeal`, the compiled part of the `squeal` Python module: a
//! model handle and one function per library call. Requests go in and
//! results come out as the JSON of the library's result types (the same
//! text the command line writes), so a Python result equals the CLI's
//! file bit for bit; the Python layer (`python/squeal/__init__.py`) turns
//! them into numpy arrays and objects.
//!
//! Every long call releases the GIL; the progress callback and Ctrl-C are
//! served between the library's progress lines (`calls::run`).

mod allocator;
mod calls;
mod errors;
mod model;

use pyo3::prelude::*;

/// Threads for faer's dense kernels and rayon's parallel sweeps, as the
/// command line's `--threads N`: set once per process, before any call.
#[pyfunction]
fn set_threads(n: usize) -> PyResult<()> {
    if n == 0 {
        return Err(errors::bad_input("threads: give at least 1"));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global()
        .map_err(|e| errors::bad_input(format!("threads: {e} (set them once, before any computation)")))?;
    faer::set_global_parallelism(if n == 1 {
        faer::Par::Seq
    } else {
        faer::Par::rayon(n)
    });
    Ok(())
}

#[pymodule]
fn _squeal(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // The command line's default: the dense kernels on one thread (faster
    // below about a thousand rows on two cores), so that results are the
    // command line's to the last bit.
    faer::set_global_parallelism(faer::Par::Seq);
    allocator::keep_freed_memory();
    m.add_function(wrap_pyfunction!(set_threads, m)?)?;
    m.add_class::<model::PyModel>()?;
    m.add("SquealError", m.py().get_type::<errors::SquealError>())?;
    m.add("ConvergenceError", m.py().get_type::<errors::ConvergenceError>())?;
    m.add(
        "StableEquilibriumError",
        m.py().get_type::<errors::StableEquilibriumError>(),
    )?;
    m.add_function(wrap_pyfunction!(calls::default_settings, m)?)?;
    m.add_function(wrap_pyfunction!(calls::default_integrate, m)?)?;
    m.add_function(wrap_pyfunction!(calls::compare, m)?)?;
    m.add_function(wrap_pyfunction!(calls::map_run, m)?)?;
    m.add_function(wrap_pyfunction!(calls::map_column, m)?)?;
    m.add_function(wrap_pyfunction!(calls::map_gather, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
