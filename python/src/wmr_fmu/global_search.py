"""Global, derivative-free tuning beyond the paper's gradient descent (docs/OPTIMIZER.md,
"Global methods"): a multi-start of the gradient method and CMA-ES (the `cma` package).

The Rust `wmr-tuner` implements the same document. Multi-start draws its starts from the same
SplitMix64 stream with the same arithmetic and runs the same gradient method, so the two twins
reach the same multi-start result; CMA-ES comes from different libraries on each side (the
`cmaes` crate, pycma here), so only its rules agree (penalty, box, budget, restarts, polish),
not its numbers. Like `optimizer`, this module knows nothing about FMUs: it asks a batch
evaluator for outcomes, whose results come back in request order, so the worker count never
changes anything.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from .optimizer import BatchEvaluator, IterationRecord, Optimizer, Point, Settings, Vector

#: Added to the violation of an infeasible point so it ranks after every feasible point.
INFEASIBLE = 1e9
#: The violation term is capped here, so an infeasible point ranks before a failed one.
_VIOLATION_CAP = 1e8
#: The rank value of a failed run (or one whose numbers are not comparable): last of all.
FAILED = 2.0 * INFEASIBLE

METHODS = ("multistart", "cmaes")

_MASK = (1 << 64) - 1


class SplitMix64:
    """Steele, Lea and Flood's SplitMix64: the global methods' specified random stream."""

    def __init__(self, seed: int) -> None:
        self._state = seed & _MASK

    def next_u64(self) -> int:
        """The next 64 random bits."""
        self._state = (self._state + 0x9E3779B97F4A7C15) & _MASK
        z = self._state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
        return z ^ (z >> 31)

    def next_float(self) -> float:
        """A uniform number in [0, 1): the top 53 bits scaled by 2**-53 (exact)."""
        return (self.next_u64() >> 11) * (1.0 / (1 << 53))


@dataclass(frozen=True)
class GlobalSettings:
    """The global methods' settings, with docs/OPTIMIZER.md's defaults (the Rust twin's)."""

    #: Simulations the global search may run beyond the gradient run from the start.
    budget: int = 3000
    #: Seeds every random choice (multi-start points, CMA-ES restarts).
    seed: int = 1
    #: CMA-ES initial step size σ0, in log units.
    sigma0: float = 2.0
    #: CMA-ES population size of the first run; each restart doubles it (IPOP).
    population: int = 8
    #: A CMA-ES run restarts once its best value per generation spans less than this over the
    #: last 10 + 30·5/λ generations (TolFunHist, in s).
    tol_fun_hist: float = 1e-2
    #: Multi-start points are uniform in the box ∩ [u0 − spread, u0 + spread] (log units).
    spread: float = 1.5

    def __post_init__(self) -> None:
        """Reject settings the methods cannot run with (the Rust twin's rules)."""
        rules = (
            (
                "budget",
                self.budget >= 1,
                "must be at least 1 simulation (the global search runs on top of the gradient run)",
            ),
            (
                "sigma0",
                self.sigma0 > 0.0 and math.isfinite(self.sigma0),
                "must be positive and finite",
            ),
            ("population", self.population >= 2, "must be at least 2"),
            (
                "tol_fun_hist",
                self.tol_fun_hist >= 0.0 and math.isfinite(self.tol_fun_hist),
                "must be finite and not negative",
            ),
            (
                "spread",
                self.spread > 0.0 and math.isfinite(self.spread),
                "must be positive and finite",
            ),
        )
        for name, ok, rule in rules:
            if not ok:
                raise ValueError(f"global setting {name} = {getattr(self, name)} {rule}")


def penalised(point: Point) -> float:
    """J_pen: J when feasible, INFEASIBLE + min(g, 1e8) when not, FAILED when the run failed."""
    if point.outcome.failed:
        return FAILED
    if point.feasible:
        return point.objective if math.isfinite(point.objective) else FAILED
    g = point.violation
    if math.isnan(g):
        return FAILED
    return INFEASIBLE + min(g, _VIOLATION_CAP)


class LogBox:
    """The box of docs/OPTIMIZER.md in log coordinates and on ζ."""

    def __init__(self, lower: Vector, upper: Vector) -> None:
        self.lower, self.upper = lower, upper
        self.lo = tuple(math.log(x) for x in lower)
        self.hi = tuple(math.log(x) for x in upper)

    def clamp(self, u: Sequence[float]) -> tuple[Vector, float]:
        """`u` clamped into the box, and the squared distance it moved."""
        inside = tuple(min(max(float(x), lo), hi) for x, lo, hi in zip(u, self.lo, self.hi))
        moved = 0.0
        for x, y in zip(u, inside):
            moved += (float(x) - y) * (float(x) - y)
        return inside, moved

    def gains(self, u: Sequence[float]) -> Vector:
        """ζ = exp(u), clamped into the box on ζ too (exp(ln 1e3) can round above 1e3)."""
        return tuple(min(max(math.exp(x), lo), hi) for x, lo, hi in zip(u, self.lower, self.upper))


@dataclass(frozen=True)
class Candidate:
    """A feasible point a search produced, and where from: `gradient` (the run from the
    start), `start k` (multi-start run k), `cmaes` (a sample) or `polish`."""

    source: str
    point: Point

    @property
    def objective(self) -> float:
        """The J it is ranked by."""
        return self.point.objective


@dataclass(frozen=True)
class RunSummary:
    """One sub-run: a CMA-ES run, a multi-start run or the polish."""

    kind: str
    index: int
    start: Vector
    population: int | None
    steps: int
    evaluations: int
    stop: str
    best: Point | None


@dataclass(frozen=True)
class Progress:
    """After every CMA-ES generation and gradient iteration of the search."""

    stage: str
    run: int
    step: int
    #: Simulations of the global search so far.
    evaluations: int
    budget: int
    #: The gradient iterate's J, or the generation's best J_pen.
    current: float
    #: Best feasible J so far, the reference included (+∞ while there is none).
    best_objective: float
    best_settling_time: float
    best_gains: Vector | None


@dataclass
class GlobalResult:
    """The result of a search: the best candidate (the global scheme) and how it was found."""

    method: str
    settings: GlobalSettings
    best: Candidate | None
    candidates: list[Candidate] = field(default_factory=list)
    runs: list[RunSummary] = field(default_factory=list)
    #: Simulations of the global search (at most the budget).
    evaluations: int = 0
    #: Simulations of the gradient run from the start.
    reference_evaluations: int = 0

    @property
    def total_evaluations(self) -> int:
        """The reference gradient run and the global search together."""
        return self.reference_evaluations + self.evaluations


def best_of(candidates: Sequence[Candidate]) -> Candidate | None:
    """The first candidate with the smallest J: the gradient run's wins ties."""
    best: Candidate | None = None
    for c in candidates:
        if best is None or c.objective < best.objective:
            best = c
    return best


class _Search:
    """The state a search shares between its stages."""

    def __init__(
        self,
        evaluate: BatchEvaluator,
        tau_limits: tuple[float, float],
        start: Vector,
        settings: Settings,
        global_settings: GlobalSettings,
        on_progress: Callable[[Progress], None] | None,
    ) -> None:
        self.evaluate = evaluate
        self.tau_limits = tau_limits
        self.start = start
        self.settings = settings
        self.cfg = global_settings
        self.box = LogBox(settings.lower, settings.upper)
        self.on_progress = on_progress
        self.spent = 0
        self.candidates: list[Candidate] = []
        self.runs: list[RunSummary] = []
        # Turns CMA-ES outcomes into Points (J, ratios, feasibility) the gradient method's way.
        self.points = Optimizer(evaluate, tau_limits, settings)

    @property
    def remaining(self) -> int:
        return self.cfg.budget - self.spent

    @property
    def smallest_useful_run(self) -> int:
        """One gradient iteration plus its start: below this a run cannot move."""
        return 1 + 2 * len(self.start) + self.settings.line_search_points

    def offer(self, source: str, point: Point | None) -> None:
        if point is not None and point.feasible:
            self.candidates.append(Candidate(source, point))

    def progress(
        self,
        stage: str,
        run: int,
        step: int,
        evaluations: int,
        current: float,
        extra: tuple[float, float, Vector] | None = None,
    ) -> None:
        if self.on_progress is None:
            return
        best = best_of(self.candidates)
        known = (
            None
            if best is None
            else (best.objective, best.point.outcome.settling_time, best.point.zeta)
        )
        if extra is not None and (known is None or extra[0] < known[0]):
            known = extra
        self.on_progress(
            Progress(
                stage=stage,
                run=run,
                step=step,
                evaluations=evaluations,
                budget=self.cfg.budget,
                current=current,
                best_objective=math.inf if known is None else known[0],
                best_settling_time=math.inf if known is None else known[1],
                best_gains=None if known is None else known[2],
            )
        )

    def gradient_run(self, stage: str, run: int, start: Vector, cap: int):
        spent = self.spent

        def observe(record: IterationRecord) -> None:
            extra = (
                (record.objective, record.settling_time, record.zeta) if record.phase == 2 else None
            )
            self.progress(
                stage, run, record.iteration, spent + record.evaluations, record.objective, extra
            )

        optimizer = Optimizer(self.evaluate, self.tau_limits, self.settings, observe)
        result = optimizer.run(start, max_evaluations=cap)
        self.spent += result.evaluations
        return result


def _multistart(search: _Search) -> None:
    """Gradient runs from SplitMix64 starts until fewer simulations remain than one iteration."""
    u0 = tuple(math.log(x) for x in search.start)
    spread = search.cfg.spread
    a = tuple(max(lo, u - spread) for lo, u in zip(search.box.lo, u0))
    b = tuple(min(hi, u + spread) for hi, u in zip(search.box.hi, u0))
    rng = SplitMix64(search.cfg.seed)
    index = 0
    while search.remaining >= search.smallest_useful_run:
        index += 1
        u = []
        for ai, bi in zip(a, b):
            u.append(ai + rng.next_float() * (bi - ai))
        start = search.box.gains(u)
        started = search.spent
        result = search.gradient_run("explore", index, start, search.remaining)
        search.runs.append(
            RunSummary(
                "start",
                index,
                start,
                None,
                result.iterations,
                search.spent - started,
                result.stop,
                result.best,
            )
        )
        search.offer(f"start {index}", result.best)


def _cmaes(search: _Search) -> None:
    """CMA-ES runs (IPOP restarts) within the budget less the polish's tenth, then the polish."""
    import cma  # only this method needs it

    cfg, settings = search.cfg, search.settings
    polish_most = 1 + settings.max_iterations * (
        2 * len(search.start) + settings.line_search_points
    )
    cma_budget = cfg.budget - min(cfg.budget // 10, polish_most)
    mean, _ = search.box.clamp([math.log(x) for x in search.start])
    seeds = SplitMix64(cfg.seed)
    population = cfg.population
    best: Point | None = None
    restart = 0
    while search.spent + population <= cma_budget:
        # pycma takes a 32-bit seed and treats 0 as "seed from the clock".
        seed = seeds.next_u64() % (2**32 - 1) + 1
        es = cma.CMAEvolutionStrategy(
            list(mean),
            cfg.sigma0,
            {
                "popsize": population,
                "seed": seed,
                "verbose": -9,
                "tolfunhist": cfg.tol_fun_hist,
            },
        )
        started = search.spent
        generations = 0
        run_best: Point | None = None
        stop = "budget"
        while search.spent + population <= cma_budget:
            samples = es.ask()
            clamped = [search.box.clamp(x) for x in samples]
            zetas = [search.box.gains(inside) for inside, _ in clamped]
            outcomes = search.evaluate(zetas)
            search.spent += population
            generations += 1
            values = []
            for (inside, moved), zeta, outcome in zip(clamped, zetas, outcomes):
                point = search.points.point(inside, zeta, outcome)
                values.append(penalised(point) + moved)
                if point.feasible and (run_best is None or point.objective < run_best.objective):
                    run_best = point
            es.tell(samples, values)
            if run_best is not None and (best is None or run_best.objective < best.objective):
                best = run_best
            extra = (
                None if best is None else (best.objective, best.outcome.settling_time, best.zeta)
            )
            search.progress("explore", restart, generations, search.spent, min(values), extra)
            reasons = es.stop()
            if reasons:
                stop = "+".join(str(k) for k in reasons)
                break
        search.runs.append(
            RunSummary(
                "cmaes",
                restart,
                search.box.gains(mean),
                population,
                generations,
                search.spent - started,
                stop,
                run_best,
            )
        )
        restart += 1
        population *= 2
    if best is None:
        return
    search.offer("cmaes", best)
    if search.remaining >= search.smallest_useful_run:
        started = search.spent
        result = search.gradient_run("polish", 0, best.zeta, search.remaining)
        search.runs.append(
            RunSummary(
                "polish",
                0,
                best.zeta,
                None,
                result.iterations,
                search.spent - started,
                result.stop,
                result.best,
            )
        )
        search.offer("polish", result.best)


def explore(
    method: str,
    evaluate: BatchEvaluator,
    tau_limits: tuple[float, float],
    start: Sequence[float],
    reference_best: Point | None,
    reference_evaluations: int,
    settings: Settings = Settings(),
    global_settings: GlobalSettings = GlobalSettings(),
    on_progress: Callable[[Progress], None] | None = None,
) -> GlobalResult:
    """The global search `method` from `start`, given the gradient method's result there."""
    if method not in METHODS:
        raise ValueError(f"unknown global method {method!r}; expected one of {METHODS}")
    search = _Search(evaluate, tau_limits, tuple(start), settings, global_settings, on_progress)
    search.offer("gradient", reference_best)
    if method == "multistart":
        _multistart(search)
    else:
        _cmaes(search)
    return GlobalResult(
        method=method,
        settings=global_settings,
        best=best_of(search.candidates),
        candidates=search.candidates,
        runs=search.runs,
        evaluations=search.spent,
        reference_evaluations=reference_evaluations,
    )


def search(
    method: str,
    evaluate: BatchEvaluator,
    tau_limits: tuple[float, float],
    start: Sequence[float],
    settings: Settings = Settings(),
    global_settings: GlobalSettings = GlobalSettings(),
    on_progress: Callable[[Progress], None] | None = None,
) -> GlobalResult:
    """The gradient method from `start`, then `explore` from it."""
    reference = Optimizer(evaluate, tau_limits, settings).run(start)
    return explore(
        method,
        evaluate,
        tau_limits,
        start,
        reference.best,
        reference.evaluations,
        settings,
        global_settings,
        on_progress,
    )
