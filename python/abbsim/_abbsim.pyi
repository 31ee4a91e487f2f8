"""Type stubs of the compiled extension abbsim._abbsim."""

from collections.abc import Sequence
from typing import Any, final

import numpy as np
import numpy.typing as npt

__version__: str

class AbbError(Exception): ...
class ParameterError(AbbError): ...
class NoEquilibriumError(AbbError): ...
class ConvergenceError(AbbError): ...
class PanicException(BaseException): ...

@final
class Params:
    def __new__(cls, **kwargs: float | str) -> Params: ...
    @staticmethod
    def paper() -> Params: ...
    @staticmethod
    def from_ratios(**kwargs: float | str) -> Params: ...
    @staticmethod
    def rodrigues_2011(
        *,
        mass_ratio: float,
        eccentricity_ratio: float,
        couple: float = 0.0,
        imbalance_phase: float = 0.0,
        drag_ratio: float = 0.01,
        omega_ratio: float = 3.0,
    ) -> Params: ...
    @property
    def couple(self) -> float: ...
    @property
    def imbalance_phase(self) -> float: ...
    @property
    def race_ratio(self) -> float: ...
    def replace(self, **kwargs: float | str) -> Params: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, tuple[list[float], int]]: ...
    @property
    def omega0(self) -> float: ...
    @property
    def ndof(self) -> int: ...
    @property
    def rotor(self) -> str: ...
    @property
    def n_balls(self) -> int: ...
    @property
    def M(self) -> float: ...
    @property
    def m(self) -> float: ...
    @property
    def R(self) -> float: ...
    @property
    def L(self) -> float: ...
    @property
    def EI(self) -> float: ...
    @property
    def J(self) -> float: ...
    @property
    def Jz(self) -> float: ...
    @property
    def eps(self) -> float: ...
    @property
    def D(self) -> float: ...
    @property
    def c_t(self) -> float: ...
    @property
    def c_r(self) -> float: ...
    @property
    def omega(self) -> float: ...
    @property
    def omega_ratio(self) -> float: ...
    @property
    def mass_ratio(self) -> float: ...
    @property
    def eccentricity_ratio(self) -> float: ...
    @property
    def drag_ratio(self) -> float: ...
    @property
    def zeta_t(self) -> float: ...
    @property
    def zeta_r(self) -> float: ...
    @property
    def length_ratio(self) -> float: ...
    @property
    def inertia_ratio(self) -> float: ...
    @property
    def polar_inertia_ratio(self) -> float: ...

@final
class Spin:
    def __new__(
        cls,
        kind: str,
        values: Sequence[float],
        t: Sequence[float] | None = None,
        omega: Sequence[float] | None = None,
    ) -> Spin: ...
    @staticmethod
    def constant(omega: float) -> Spin: ...
    @staticmethod
    def ramp(omega_from: float, omega_to: float, duration: float, start: float = 0.0) -> Spin: ...
    @staticmethod
    def table(t: Sequence[float], omega: Sequence[float]) -> Spin: ...
    @staticmethod
    def motor(
        stall_torque: float, omega_no_load: float, omega_start: float = 0.0, inertia: float = 0.0
    ) -> Spin: ...
    @property
    def kind(self) -> str: ...
    @property
    def kinks(self) -> list[float]: ...
    def omega(self, t: float) -> float: ...
    def omega_dot(self, t: float) -> float: ...
    def __getnewargs__(self) -> tuple[str, list[float], list[float] | None, list[float] | None]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(
        self,
    ) -> tuple[type[Spin], tuple[str, list[float], list[float] | None, list[float] | None]]: ...

# -- the typed raw results the Python result classes are built from (read-only arrays)
_OUTCOMES: tuple[str, ...]
_MAP_VERDICTS: tuple[str, ...]
_WHIRLS: tuple[str, ...]

@final
class RawSolution:
    @property
    def t(self) -> npt.NDArray[np.float64]: ...
    @property
    def q(self) -> npt.NDArray[np.float64]: ...
    @property
    def qdot(self) -> npt.NDArray[np.float64]: ...
    @property
    def omega(self) -> npt.NDArray[np.float64]: ...
    @property
    def torque(self) -> npt.NDArray[np.float64]: ...
    @property
    def success(self) -> bool: ...
    @property
    def message(self) -> str: ...
    @property
    def method(self) -> str: ...
    @property
    def nfev(self) -> int: ...
    @property
    def njev(self) -> int: ...
    @property
    def nlu(self) -> int: ...
    @property
    def steps(self) -> int: ...
    @property
    def rejected(self) -> int: ...
    @property
    def newton_iterations(self) -> int: ...
    @property
    def newton_failures(self) -> int: ...

@final
class RawEnsemble:
    @property
    def codes(self) -> npt.NDArray[np.uint8]: ...
    @property
    def final_q(self) -> npt.NDArray[np.float64]: ...
    @property
    def final_qdot(self) -> npt.NDArray[np.float64]: ...
    @property
    def peak_r(self) -> npt.NDArray[np.float64]: ...
    @property
    def late_peak_r(self) -> npt.NDArray[np.float64]: ...
    @property
    def settle_time(self) -> npt.NDArray[np.float64]: ...
    @property
    def error_index(self) -> npt.NDArray[np.int64]: ...
    @property
    def error_text(self) -> list[str]: ...
    @property
    def store_times(self) -> npt.NDArray[np.float64]: ...
    @property
    def stored(self) -> npt.NDArray[np.float64]: ...
    @property
    def sample_times(self) -> npt.NDArray[np.float64]: ...
    @property
    def method(self) -> str: ...
    @property
    def ndof(self) -> int: ...

@final
class RawBoundaryCurve:
    @property
    def from_verdict(self) -> str: ...
    @property
    def to_verdict(self) -> str: ...
    @property
    def direction(self) -> str: ...
    @property
    def x(self) -> npt.NDArray[np.float64]: ...
    @property
    def y(self) -> npt.NDArray[np.float64]: ...

@final
class RawStabilityMap:
    @property
    def codes(self) -> npt.NDArray[np.uint8]: ...
    @property
    def abscissa(self) -> npt.NDArray[np.float64]: ...
    @property
    def x(self) -> npt.NDArray[np.float64]: ...
    @property
    def y(self) -> npt.NDArray[np.float64]: ...
    @property
    def method(self) -> str: ...
    @property
    def failures(self) -> int: ...
    @property
    def first_failure(self) -> str | None: ...
    @property
    def fallbacks(self) -> int: ...
    @property
    def curves(self) -> tuple[RawBoundaryCurve, ...]: ...
    @property
    def crossings(self) -> npt.NDArray[np.float64]: ...
    @property
    def evaluations(self) -> int: ...

@final
class RawCampbell:
    @property
    def n_modes(self) -> int: ...
    @property
    def eigenvalue(self) -> npt.NDArray[np.complex128]: ...
    @property
    def eigenvalue_rotating(self) -> npt.NDArray[np.complex128]: ...
    @property
    def frequency(self) -> npt.NDArray[np.float64]: ...
    @property
    def whirl_code(self) -> npt.NDArray[np.uint8]: ...
    @property
    def log_dec(self) -> npt.NDArray[np.float64]: ...
    @property
    def damping_ratio(self) -> npt.NDArray[np.float64]: ...
    @property
    def rotor_share(self) -> npt.NDArray[np.float64]: ...
    @property
    def ball_share(self) -> npt.NDArray[np.float64]: ...
    @property
    def stable(self) -> npt.NDArray[np.bool_]: ...
    @property
    def line(self) -> npt.NDArray[np.int64]: ...

def _eom(
    p: Params, q: npt.NDArray[np.float64], qdot: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

def _stability_map(
    p: Params,
    x_name: str,
    x_values: npt.NDArray[np.float64],
    y_name: str,
    y_values: npt.NDArray[np.float64],
    method: str = "fast",
    n_threads: int | None = None,
    boundary: bool = True,
    rel_tol: float = 1e-6,
    progress: Any = None,
) -> RawStabilityMap: ...
def _map_check(
    p: Params,
    x_name: str,
    x_values: npt.NDArray[np.float64],
    y_name: str,
    y_values: npt.NDArray[np.float64],
    method: str = "fast",
    n_threads: int | None = None,
) -> None: ...

@final
class StabilityResult:
    def __eq__(self, other: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...
    @property
    def verdict(self) -> str: ...
    @property
    def stable(self) -> bool: ...
    @property
    def abscissa(self) -> float: ...
    @property
    def eigenvalues(self) -> npt.NDArray[np.complex128]: ...
    @property
    def routh_hurwitz(self) -> str | None: ...
    @property
    def char_poly(self) -> npt.NDArray[np.float64]: ...
    @property
    def equilibrium(self) -> npt.NDArray[np.float64]: ...
    @property
    def structural_zeros(self) -> int: ...

@final
class UnbalancedEquilibrium:
    def __eq__(self, other: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...
    @property
    def r(self) -> float: ...
    @property
    def psi(self) -> float: ...
    @property
    def alpha(self) -> float: ...
    @property
    def beta(self) -> float: ...
    @property
    def phi(self) -> npt.NDArray[np.float64]: ...
    @property
    def q(self) -> npt.NDArray[np.float64]: ...
    @property
    def stable(self) -> bool: ...
    @property
    def abscissa(self) -> float: ...

def _stability(p: Params) -> StabilityResult: ...
def _verdict_fast(p: Params) -> tuple[str, float | None, bool]: ...
def _balanced_equilibrium(p: Params) -> npt.NDArray[np.float64]: ...
def _unbalanced_equilibria(p: Params) -> list[UnbalancedEquilibrium]: ...
def _natural_frequencies(p: Params) -> tuple[float, float]: ...
def _onset_speeds(p: Params, lo: float, hi: float) -> list[tuple[float, str, str]]: ...
def _campbell(p: Params, omega: list[float], balancer: bool) -> RawCampbell: ...
def _critical_speeds(p: Params, lo: float, hi: float) -> npt.NDArray[np.float64]: ...
def _continuation(
    p: Params, param: str, lo: float, hi: float, start: list[float] | None = None
) -> tuple[
    list[float],
    list[list[float]],
    list[bool],
    list[tuple[str, float, list[float], float | None, float | None, bool]],
    int,
    list[tuple[str, float]],
]: ...
def _bifurcation_curve(
    p: Params,
    kind: str,
    x: str,
    x0: float,
    y: str,
    lo: float,
    hi: float,
    start: list[float] | None = None,
    x_window: tuple[float, float] | None = None,
    x_bounds: tuple[float, float] | None = None,
    max_step: float | None = None,
) -> tuple[
    list[float],
    list[float],
    list[list[float]],
    list[float],
    list[float],
    list[float],
    list[tuple[str, float, float]],
    list[tuple[str, float]],
    int,
    int,
]: ...

def _periodic_orbits(
    p: Params,
    param: str,
    lo: float,
    hi: float,
    hopf: tuple[float, list[float]] | None = None,
    start: tuple[list[float], float] | None = None,
    rotation: list[int] | None = None,
    max_points: int = 200,
    segments: int = 4,
    steps_per_segment: int = 150,
    step: float = 0.01,
    max_step: float = 0.1,
) -> tuple[
    list[float],
    list[float],
    list[list[tuple[float, float]]],
    list[bool],
    list[float],
    list[list[float]],
    list[tuple[str, float, float, list[tuple[float, float]], list[float], bool]],
    int,
    list[str],
]: ...

def _simulate(
    p: Params,
    t_end: float,
    y0: npt.NDArray[np.float64] | None = None,
    t_eval: npt.NDArray[np.float64] | None = None,
    method: str = "generalized-alpha",
    rtol: float = 1e-08,
    atol: float = 1e-10,
    dt: float | None = None,
    rho_inf: float = 0.8,
    first_step: float | None = None,
    max_step: float | None = None,
    max_steps: int = 50000000,
    spin: Spin | None = None,
) -> RawSolution: ...
def _state_from_paper(
    p: Params,
    r: float,
    psi: float,
    alpha: float,
    beta: float,
    phi: npt.NDArray[np.float64],
    r_dot: float,
    psi_dot: float,
    alpha_dot: float,
    beta_dot: float,
    phi_dot: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]: ...
def _paper_initial_state(p: Params) -> npt.NDArray[np.float64]: ...

def _panic_for_tests(message: str) -> None: ...
def _params_from_state(
    fields: list[float], n_balls: int, rotor: str = ..., slots: list[float] | None = ...
) -> Params: ...
def _stability_result_from_state(state: tuple[Any, ...]) -> StabilityResult: ...
def _unbalanced_from_state(state: tuple[Any, ...]) -> UnbalancedEquilibrium: ...

def _trace_map(
    p: Params,
    x_name: str,
    x_values: npt.NDArray[np.float64],
    y_name: str,
    y_values: npt.NDArray[np.float64],
    codes: npt.NDArray[np.uint8],
    abscissa: npt.NDArray[np.float64],
    method: str = "fast",
    n_threads: int | None = None,
    rel_tol: float = 1e-6,
) -> RawStabilityMap: ...
def _ensemble(
    params: list[Params],
    y0: npt.NDArray[np.float64] | None,
    k: int,
    t_end: float,
    method: str,
    rtol: float,
    atol: float,
    rho_inf: float,
    first_step: float | None,
    max_step: float | None,
    max_steps: int,
    samples: int,
    store_times: npt.NDArray[np.float64] | None,
    criteria: tuple[float, float, float, float, float],
    n_threads: int | None = None,
    chunk: int | None = None,
    progress: Any = None,
) -> RawEnsemble: ...
def _basin(
    p: Params,
    y0: npt.NDArray[np.float64],
    x_name: str,
    x_values: npt.NDArray[np.float64],
    y_name: str,
    y_values: npt.NDArray[np.float64],
    start: int,
    end: int,
    t_end: float,
    method: str,
    rtol: float,
    atol: float,
    rho_inf: float,
    first_step: float | None,
    max_step: float | None,
    max_steps: int,
    samples: int,
    criteria: tuple[float, float, float, float, float],
    n_threads: int | None = None,
    chunk: int | None = None,
    progress: Any = None,
) -> RawEnsemble: ...
def _ensemble_check(
    ndof: int,
    k: int,
    t_end: float,
    method: str,
    rtol: float,
    atol: float,
    rho_inf: float,
    first_step: float | None,
    max_step: float | None,
    max_steps: int,
    samples: int,
    store_times: npt.NDArray[np.float64] | None,
    criteria: tuple[float, float, float, float, float],
    n_threads: int | None = None,
    chunk: int | None = None,
) -> None: ...
def _basin_check(
    p: Params,
    y0: npt.NDArray[np.float64],
    x_name: str,
    x_values: npt.NDArray[np.float64],
    y_name: str,
    y_values: npt.NDArray[np.float64],
    t_end: float,
    method: str,
    rtol: float,
    atol: float,
    rho_inf: float,
    first_step: float | None,
    max_step: float | None,
    max_steps: int,
    samples: int,
    criteria: tuple[float, float, float, float, float],
    n_threads: int | None = None,
    chunk: int | None = None,
) -> None: ...
def _basin_starts(
    p: Params,
    y0: npt.NDArray[np.float64],
    x_name: str,
    x_values: npt.NDArray[np.float64],
    y_name: str,
    y_values: npt.NDArray[np.float64],
    start: int,
    end: int,
) -> npt.NDArray[np.float64]: ...

# -- the one command line (crates/abbsim-cli) and its shared figure definitions
def _cli_main(argv: list[str]) -> int: ...
def _paper_figures() -> tuple[
    tuple[str, tuple[float, float], str],
    list[tuple[str, str, tuple[float, float], str, str]],
    list[tuple[str, str, str]],
]: ...
