"""Type stubs of the Rust extension `pgdsl._pgdsl` (python/src/). Use the package's own
functions (`pgdsl.read_network`, `pgdsl.design`, `pgdsl.Scenario`, ...): they turn what
these return (JSON text, float64 columns as bytes) into DataFrames."""

from typing import Any, Callable, Dict, List, Optional, Tuple, Union

__version__: str

class PgdslError(Exception):
    """Every error of pgdsl; its message says what and where."""

class InputError(PgdslError):
    """A file or an option the tool cannot use (file, line, field and value)."""

class DesignError(PgdslError):
    """A controller that cannot be designed."""

class SimulationError(PgdslError):
    """A simulation that failed."""

ProgressCallback = Optional[Callable[[int, int], Any]]

def read_network(
    network: str,
    dynamics: Optional[str] = None,
    infinite: List[str] = ...,
    islands: str = "refuse",
    frequency: float = 60.0,
) -> str:
    """JSON: `network, dynamics, base_mva, buses[], machines[], max_mismatch_pu, iterations, warnings`."""

def design_network_json(
    network: str,
    dynamics: str,
    infinite: List[str] = ...,
    control_loop: str = "excitation",
    machines: Optional[List[str]] = None,
    frequency: float = 60.0,
    islands: str = "refuse",
    topologies: Optional[str] = None,
    e_q_max_factor: float = 1.2,
    field_ceiling: float = 5.0,
    t_d0_uncertainty: float = 0.1,
    method: str = "paper",
    mu: Optional[float] = None,
    valve_lag: Optional[float] = None,
) -> Tuple[str, str]:
    """(JSON report, design file TOML text)."""

def sweep(path: str, threads: Optional[int] = None, progress: ProgressCallback = None) -> Tuple[str, str]:
    """(JSON result, CSV text) of a sweep file."""

def merge_shards(shards: List[Tuple[str, str]]) -> Tuple[str, str, Optional[str]]:
    """(JSON screening, screen.csv text, warning) from `(name, shard JSON)` pairs."""

def machine_columns() -> List[str]:
    """The per-machine columns of a trace, in CSV order."""

class Scenario:
    @staticmethod
    def load(path: str) -> "Scenario": ...
    @staticmethod
    def parse(text: str, source: str) -> "Scenario": ...
    @staticmethod
    def from_json(text: str, source: str) -> "Scenario": ...
    def with_controllers(self, controllers: List[str]) -> "Scenario": ...
    @property
    def name(self) -> str: ...
    @property
    def title(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def horizon(self) -> float: ...
    @property
    def controllers(self) -> List[str]: ...
    @property
    def readings(self) -> List[str]: ...
    @property
    def machines(self) -> List[str]: ...
    @property
    def warnings(self) -> List[str]: ...
    def simulate(self, certificate: bool = False, progress: ProgressCallback = None) -> List[Dict[str, Any]]:
        """Per run: `reading, controller, verdict, report` (JSON), `accuracy_warning`,
        `columns` (CSV names) and `data` (bytes of float64 per numeric column, str lists for
        the limit flags)."""
    def modes(self, count: int = 10, period: Optional[float] = None) -> str:
        """JSON, the `analyses` of `pgdsl modes --json` (with `period`, of `--period`)."""
        ...
    def sampling_bound(self) -> str:
        """JSON, the `analyses` of `pgdsl modes --sampling-bound --json`."""
        ...
    def cct(
        self,
        tol: float = 1e-3,
        upper: float = 1.0,
        scan: int = 10,
        reclosing: str = "keep_open_interval",
        progress: ProgressCallback = None,
    ) -> str:
        """JSON rows, as `pgdsl cct --json`."""
    def screen(
        self,
        lines: Optional[str] = None,
        tol: float = 1e-3,
        upper: float = 1.0,
        scan: int = 10,
        threads: Optional[int] = None,
        shard: Optional[Tuple[int, int]] = None,
        progress: ProgressCallback = None,
    ) -> Tuple[str, str]:
        """(JSON of the screening or of the shard, CSV of its rows)."""
