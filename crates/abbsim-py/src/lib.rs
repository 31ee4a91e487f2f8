//! Python bindings of abbsim: thin wrappers over the pure Rust API of abbsim-core and
//! abbsim-sweep. Each area has its own file; this file only registers them.

mod bifurcation;
mod cli;
mod ensemble;
mod eom;
mod errors;
mod friction;
mod integrate;
mod modal;
mod params;
mod raw;
mod spin;
mod stability;
mod sweep;
mod system;
mod value;

use pyo3::prelude::*;

#[pymodule]
fn _abbsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<params::PyParams>()?;
    system::register(m)?;
    m.add_function(wrap_pyfunction!(eom::eom_py, m)?)?;
    m.add_function(wrap_pyfunction!(errors::_panic_for_tests, m)?)?;
    // -- registrations of further areas go below, one block per file --
    m.add_function(wrap_pyfunction!(sweep::stability_map_py, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::trace_map_py, m)?)?;
    m.add_class::<stability::PyStabilityResult>()?;
    m.add_class::<stability::PyUnbalanced>()?;
    m.add_function(wrap_pyfunction!(stability::stability_py, m)?)?;
    m.add_function(wrap_pyfunction!(stability::verdict_fast_py, m)?)?;
    m.add_function(wrap_pyfunction!(stability::balanced_py, m)?)?;
    m.add_function(wrap_pyfunction!(stability::unbalanced_py, m)?)?;
    m.add_function(wrap_pyfunction!(stability::natural_frequencies_py, m)?)?;
    m.add_function(wrap_pyfunction!(stability::natural_frequencies_all_py, m)?)?;
    m.add_function(wrap_pyfunction!(stability::balanced_state_py, m)?)?;
    m.add_function(wrap_pyfunction!(stability::onset_speeds_py, m)?)?;
    m.add_function(wrap_pyfunction!(bifurcation::continuation_py, m)?)?;
    m.add_function(wrap_pyfunction!(bifurcation::periodic_orbits_py, m)?)?;
    m.add_function(wrap_pyfunction!(bifurcation::bifurcation_curve_py, m)?)?;
    m.add_class::<spin::PySpin>()?;
    m.add_function(wrap_pyfunction!(integrate::simulate_py, m)?)?;
    m.add_function(wrap_pyfunction!(integrate::state_from_paper_py, m)?)?;
    m.add_function(wrap_pyfunction!(integrate::paper_initial_state_py, m)?)?;
    m.add_function(wrap_pyfunction!(ensemble::ensemble_py, m)?)?;
    m.add_function(wrap_pyfunction!(ensemble::basin_py, m)?)?;
    m.add_function(wrap_pyfunction!(ensemble::basin_starts_py, m)?)?;
    m.add_function(wrap_pyfunction!(ensemble::ensemble_check_py, m)?)?;
    m.add_function(wrap_pyfunction!(ensemble::basin_check_py, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::map_check_py, m)?)?;
    m.add_function(wrap_pyfunction!(modal::campbell_py, m)?)?;
    m.add_function(wrap_pyfunction!(modal::critical_speeds_py, m)?)?;
    m.add_function(wrap_pyfunction!(modal::unbalance_response_py, m)?)?;
    m.add_function(wrap_pyfunction!(bifurcation::floquet_points_in_py, m)?)?;
    m.add_function(wrap_pyfunction!(stability::floquet_points_py, m)?)?;
    m.add_function(wrap_pyfunction!(stability::floquet_matrices_py, m)?)?;
    m.add_function(wrap_pyfunction!(modal::critical_speeds_whirl_py, m)?)?;
    m.add_function(wrap_pyfunction!(
        modal::critical_speeds_per_direction_py,
        m
    )?)?;
    m.add_function(wrap_pyfunction!(friction::held_state_py, m)?)?;
    m.add_function(wrap_pyfunction!(friction::stick_grid_py, m)?)?;
    m.add_function(wrap_pyfunction!(friction::stick_labels_py, m)?)?;
    m.add_function(wrap_pyfunction!(friction::dead_band_corners_py, m)?)?;
    m.add_function(wrap_pyfunction!(friction::freeze_speed_py, m)?)?;
    m.add_function(wrap_pyfunction!(cli::cli_main_py, m)?)?;
    m.add_function(wrap_pyfunction!(cli::paper_figures_py, m)?)?;
    // rebuilders of pickled objects (their `__reduce__`)
    m.add_function(wrap_pyfunction!(params::params_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(stability::stability_result_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(stability::unbalanced_from_state, m)?)?;
    // the typed raw results the Python result classes are built from (no dict or positional
    // tuple crosses the boundary for them), and the names of their codes in code order
    m.add_class::<integrate::RawSolution>()?;
    m.add_class::<ensemble::RawEnsemble>()?;
    m.add_class::<sweep::RawStabilityMap>()?;
    m.add_class::<sweep::RawBoundaryCurve>()?;
    m.add_class::<modal::RawCampbell>()?;
    m.add_class::<bifurcation::RawBranch>()?;
    m.add_class::<bifurcation::RawSpecialPoint>()?;
    m.add_class::<bifurcation::RawOrbitBranch>()?;
    m.add_class::<bifurcation::RawCycleSpecialPoint>()?;
    m.add_class::<bifurcation::RawCurve>()?;
    let py = m.py();
    m.add(
        "_OUTCOMES",
        pyo3::types::PyTuple::new(py, ensemble::outcome_names())?,
    )?;
    m.add(
        "_MAP_VERDICTS",
        pyo3::types::PyTuple::new(py, sweep::verdict_names())?,
    )?;
    m.add(
        "_WHIRLS",
        pyo3::types::PyTuple::new(py, modal::whirl_names())?,
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
