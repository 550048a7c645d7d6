"""Experiment plans: a TOML file naming a scenario, algorithms, swept conditions, seeds, budgets, the
evaluation and the analysis; validated with errors that name the field, expanded into runs.

    [experiment]
    name = "reaching-centering"
    scenario = "reaching"
    algorithms = ["ppo", "sac"]
    seeds = 20                 # seeds 0..19, or a list of seeds
    envs = 1                   # environments per run (one process)
    cpus_per_run = 1           # the CPU share the scheduler gives each run

    [budget]                   # training steps, per algorithm
    ppo = 4_000_000
    sac = 2_000_000

    [config]                   # scenario configuration fields for every run (twin config show SCENARIO)
    skew = "whole"

    [train]                    # twin train options for every run (TRAIN_OPTIONS)
    net = [512, 512, 512]
    [train.sac]                # ... and for one algorithm's runs
    gradient_steps = 1

    [curriculum]               # configuration in force for the first part of training
    until = 0.5
    p_right = 0.5

    [conditions]               # swept: every combination of these lists is a condition
    p_right = [0.0, 0.5, 1.0]  # a configuration field or a train option

    [variants]                 # named sets of train options, each crossed with the conditions: ablations
    full = {}
    no-intent = {intent = false}

    [evaluation]
    final_fraction = 0.1       # the measures of the last tenth of training are a run's final ones
    episodes = 25              # home: each trained agent played this many episodes on its condition
    baseline_episodes = 50     # home: the scripted and random policies, per condition

    [analysis]
    kind = "centering"         # what to work out and plot (ANALYSES)

A run is one (algorithm, variant, condition, seed); its name, e.g. `sac-p_right=0.3-seed4` or
`ppo-no-intent-sparsity=heavy-seed1`, is its folder.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import itertools
import json
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from policies.agents.options import HISTORY_OF, SAFE_FROM, ppo_rollout
from policies.scripted import can_label
from twin import config as configuration
from twin import scenarios
from twin.errors import TwinError

# centering: seed 002's; home: seed 000's (completion, recognition, latency, policy score, from evaluation
# episodes of every trained agent and the baselines); hallway: seed 001's (demonstrations, IRL offline, DQN on
# the learned reward closed loop: policies.experiments.hallway); learning: returns over training only
ANALYSES = ("centering", "hallway", "home", "learning")


class PlanError(TwinError):
    """A plan that cannot be run; the message names the field."""


def _bool(value, where):
    if not isinstance(value, bool):
        raise PlanError(f"{where} must be true or false, got {value!r}")
    return value


def _history(value, where):
    """A plan's `history`: true (the two of twin irl --history), false, or a list of history features; an
    empty list is false (and fingerprints as the plans written before the option)."""
    from policies.irl.dataset import history_of

    if not isinstance(value, (bool, list)):
        raise PlanError(f"{where} must be true, false or a list of history features, got {value!r}")
    try:
        history_of(value)
    except TwinError as error:
        raise PlanError(f"{where}: {error}") from None
    return value or False


def _whole(low: int, high: int = 2**31 - 1, allow: tuple = ()) -> Callable:
    def check(value, where):
        if isinstance(value, bool) or not isinstance(value, int):
            raise PlanError(f"{where} must be a whole number, got {value!r}")
        if value in allow:
            return value
        if not low <= value <= high:
            raise PlanError(f"{where} must be within {low}..{high}, got {value}")
        return value
    return check


def _fraction(low_open: bool = False) -> Callable:
    def check(value, where):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise PlanError(f"{where} must be a number, got {value!r}")
        if not (0 < value <= 1 if low_open else 0 <= value <= 1):
            raise PlanError(f"{where} must be within {'(0' if low_open else '[0'}, 1], got {value}")
        return float(value)
    return check


def _positive(value, where):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < float("inf"):
        raise PlanError(f"{where} must be a positive number, got {value!r}")
    return float(value)


def _positive_or_off(value, where):
    """A positive number, or false for none (TOML has no null)."""
    if value is False:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < float("inf"):
        raise PlanError(f"{where} must be a positive number or false, got {value!r}")
    return float(value)


def _discount(value, where):
    if value is False:
        return None
    return _fraction()(value, where)


def _tau_or_off(value, where):
    """The soft update's tau in (0, 1], or false for none."""
    if value is False:
        return None
    return _fraction(low_open=True)(value, where)


def _safe_from(value, where):
    if value not in SAFE_FROM:
        raise PlanError(f"{where} must be one of {', '.join(map(repr, SAFE_FROM))}, got {value!r}")
    return value


def _history_of(value, where):
    if value not in HISTORY_OF:
        raise PlanError(f"{where} must be one of {', '.join(map(repr, HISTORY_OF))}, got {value!r}")
    return value


def _net(value, where):
    if not isinstance(value, list) or not value:
        raise PlanError(f"{where} must be a list of layer sizes, e.g. [512, 512, 512], got {value!r}")
    return [_whole(1, 4096)(size, f"{where}[{i}]") for i, size in enumerate(value)]


# The `twin train` options a plan may set or sweep, with their checks (policies.agents.options.TrainOptions).
TRAIN_OPTIONS: dict[str, Callable] = {
    "intent": _bool, "warm_start": _bool, "masking": _bool, "entropy_schedule": _bool,
    "consistency_discount": _discount, "safe_kl": _positive_or_off, "safe_from": _safe_from,
    "soft_update": _tau_or_off, "net": _net,
    "learning_rate": _positive,
    "train_freq": _whole(1), "gradient_steps": _whole(1, allow=(-1,)),
    "history": _whole(0, 100), "history_of": _history_of, "action_embedding": _bool, "long_term": _whole(0, 100),
    "automaton": _bool, "automaton_every": _whole(1, 100_000), "belief_episodes": _whole(1, 1000),
    "demo_episodes": _whole(1, 1000), "dagger_rounds": _whole(0, 100), "eval_episodes": _whole(0, 1000),
    "checkpoint_every": _whole(0), "critic_warmup": _whole(0),
}


@dataclass(frozen=True)
class Run:
    """One training run of a plan: an algorithm, a condition (field -> value) and a seed."""

    name: str
    algo: str
    seed: int
    steps: int
    condition: tuple[tuple[str, Any], ...]
    config: dict[str, Any]  # configuration fields in force (the plan's and the condition's)
    train: dict[str, Any]  # train options (the plan's and the condition's)

    @property
    def label(self) -> str:
        """The run's condition and algorithm without its seed: the group it is averaged in."""
        return self.name.rsplit("-seed", 1)[0]


@dataclass(frozen=True)
class Plan:
    name: str
    scenario: str
    description: str
    deviations: tuple[str, ...]  # how the plan differs from its study's design, for the write-up
    algorithms: tuple[str, ...]
    seeds: tuple[int, ...]
    budget: dict[str, int]
    envs: int
    cpus_per_run: float
    config: dict[str, Any]
    train: dict[str, Any]
    curriculum: dict[str, Any] | None  # {"until": fraction, "overrides": {field: value}}
    conditions: dict[str, list]
    final_fraction: float
    analysis: str
    source: str = ""
    variants: dict[str, dict[str, Any]] = dataclasses.field(default_factory=dict)  # name -> train options
    # evaluation episodes per trained agent and per baseline condition ({"episodes", "baseline_episodes"})
    evaluation: dict[str, int] = dataclasses.field(default_factory=dict)
    # the hallway analysis' own stages ([demonstrations], [irl], [reward]: policies.experiments.hallway)
    study: dict[str, Any] = dataclasses.field(default_factory=dict)

    def runs(self) -> list[Run]:
        """Every (algorithm, condition, seed), in the order they are scheduled."""
        names = list(self.conditions)
        combos = list(itertools.product(*(self.conditions[n] for n in names))) or [()]
        config_fields = {f.name for f in configuration.fields(scenarios.get(self.scenario).config_class)}
        runs = []
        variants = list(self.variants.items()) or [(None, {})]
        for algo in self.algorithms:
            for variant, options in variants:
                for combo in combos:
                    condition = tuple(zip(names, combo))
                    config = {**self.config, **{k: v for k, v in condition if k in config_fields}}
                    shared = {k: v for k, v in self.train.items() if k not in self.algorithms}
                    train = {**shared, **self.train.get(algo, {}), **options,
                             **{k: v for k, v in condition if k not in config_fields}}
                    label = "-".join([algo] + ([variant] if variant else [])
                                     + [f"{k}={_show(v)}" for k, v in condition])
                    if variant:
                        condition = (("variant", variant), *condition)
                    for seed in self.seeds:
                        runs.append(Run(f"{label}-seed{seed}", algo, seed, self.budget[algo], condition, config,
                                        train))
        return runs

    def fingerprint(self) -> str:
        """What makes two plans the same experiment: everything but the name, the description, the
        deviations, the comments and the evaluation episodes, which change what is played after training,
        not what is trained (a folder of runs belongs to one fingerprint; engine.prepare lets a plan given
        more seeds continue its folder)."""
        data = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.name not in ("name", "description", "deviations", "source", "evaluation")}
        for name in ("variants", "study"):  # a plan without them keeps the fingerprint it had before them
            if not data[name]:
                del data[name]
        if "reward" in data.get("study", {}):  # and a reward without the options added later, alike
            reward = {k: v for k, v in data["study"]["reward"].items() if LATER_REWARD_OPTIONS.get(k, ...) != v}
            data["study"] = {**data["study"], "reward": reward}
            if not data["study"]["dagger"]["rounds"]:  # and without DAgger's rounds (added later)
                data["study"] = {k: v for k, v in data["study"].items() if k != "dagger"}
        return hashlib.sha256(json.dumps(data, sort_keys=True, default=list).encode()).hexdigest()


HALLWAY_DEFAULTS = {"demonstrations": {"episodes": 122, "seed": 0},
                    "reward": {"learner": "linear", "oversample": True, "epochs": 200, "history": False,
                               "log_policy": False, "advantage": False, "warm_start": False, "supervised": False},
                    "dagger": {"rounds": 0, "episodes": 30, "learner": "reward", "beta": 0.0}}
# at these values, not in the fingerprint
LATER_REWARD_OPTIONS = {"history": False, "log_policy": False, "advantage": False, "warm_start": False,
                        "supervised": False}


def step_reward(reward: dict[str, Any]) -> str:
    """The DQN's step reward, a key of policies.agents.dqn.sound.STEP_REWARDS, from a plan's [reward]."""
    return "log_policy" if reward["log_policy"] else "advantage" if reward["advantage"] else "reward"


# a cross-validation's options (twin irl / twin bc): the allowed values, or the type
IRL_OPTIONS = {"learner": ("linear", "ann", "bc"), "classes": (7, 3), "adjust": bool, "oversample": bool,
               "history": "history", "epochs": int, "folds": int, "split": ("episodes", "rows")}


def _hallway_stages(data: dict[str, Any], source: str) -> dict[str, Any]:
    """The hallway analysis' stages ([demonstrations], [irl], [reward], [dagger]:
    policies.experiments.hallway), checked, with their defaults."""
    stages: dict[str, Any] = {}
    for section in ("demonstrations", "reward", "dagger"):
        given = _table(data, section, source)
        for key in given:
            if key not in HALLWAY_DEFAULTS[section]:
                raise _unknown(f"{source}: [{section}]", key, HALLWAY_DEFAULTS[section])
        stages[section] = {**HALLWAY_DEFAULTS[section], **given}
        if section == "reward" and "epochs" not in given:
            from policies.irl.study import EPOCHS  # twin irl's default for the learner

            stages[section]["epochs"] = EPOCHS.get(stages[section]["learner"], EPOCHS["linear"])
    demos = stages["demonstrations"]
    _whole(2, 100_000)(demos["episodes"], f"{source}: field 'demonstrations.episodes'")
    _whole(0)(demos["seed"], f"{source}: field 'demonstrations.seed'")
    reward = stages["reward"]
    if reward["learner"] not in ("linear", "ann"):
        raise PlanError(f"{source}: field 'reward.learner': the DQN's reward is the linear or the ANN one (twin irl "
                        f"--reward linear|ann), got {reward['learner']!r}")
    _bool(reward["oversample"], f"{source}: field 'reward.oversample'")
    reward["history"] = _history(reward["history"], f"{source}: field 'reward.history'")
    _bool(reward["log_policy"], f"{source}: field 'reward.log_policy'")
    _bool(reward["advantage"], f"{source}: field 'reward.advantage'")
    _bool(reward["warm_start"], f"{source}: field 'reward.warm_start'")
    _bool(reward["supervised"], f"{source}: field 'reward.supervised'")
    if reward["supervised"] and not reward["warm_start"]:
        raise PlanError(f"{source}: field 'reward.supervised': the supervised term is fitted on the warm start's "
                        "states; set warm_start = true too")
    if reward["log_policy"] and reward["advantage"]:
        raise PlanError(f"{source}: fields 'reward.log_policy' and 'reward.advantage': the DQN's step reward is one "
                        "of them, not both")
    _whole(1, 100_000)(reward["epochs"], f"{source}: field 'reward.epochs'")
    dagger = stages["dagger"]
    _whole(0, 100)(dagger["rounds"], f"{source}: field 'dagger.rounds'")
    _whole(1, 100_000)(dagger["episodes"], f"{source}: field 'dagger.episodes'")
    if dagger["learner"] not in ("reward", "dqn"):
        raise PlanError(f"{source}: field 'dagger.learner': a round is driven by the last reward's argmax sound "
                        f"(\"reward\") or by a DQN trained on it (\"dqn\"), got {dagger['learner']!r}")
    if isinstance(dagger["beta"], bool) or not isinstance(dagger["beta"], (int, float)) \
            or not 0.0 <= dagger["beta"] <= 1.0:
        raise PlanError(f"{source}: field 'dagger.beta' must be a number within [0, 1], got {dagger['beta']!r}")
    stages["irl"] = {}
    for name, options in _table(data, "irl", source).items():
        where = f"{source}: field 'irl.{name}'"
        if not isinstance(options, dict) or "/" in name:
            raise PlanError(f"{where} must be a table of twin irl options, e.g. {{learner = \"linear\"}}")
        for key, value in options.items():
            kind = IRL_OPTIONS.get(key)
            if kind is None:
                raise _unknown(where, key, IRL_OPTIONS)
            if isinstance(kind, tuple) and value not in kind:
                raise PlanError(f"{where}.{key} must be one of {', '.join(map(str, kind))}, got {value!r}")
            if kind is bool:
                _bool(value, f"{where}.{key}")
            if kind == "history":
                options = {**options, key: _history(value, f"{where}.{key}")}
            if kind is int:
                _whole(2 if key == "folds" else 1, 100_000)(value, f"{where}.{key}")
        if "learner" not in options:
            raise PlanError(f"{where} names no learner (linear, ann or bc)")
        if options.get("adjust") and options.get("classes", 7) != 3:
            raise PlanError(f"{where}: the label adjustment is for 3 classes (classes = 3)")
        stages["irl"][name] = dict(options)
    return stages


def _show(value) -> str:
    if isinstance(value, list):
        return "x".join(map(str, value))
    if isinstance(value, bool):
        return "yes" if value else "no"
    return str(value)


SECTIONS = {"experiment", "budget", "config", "train", "curriculum", "conditions", "variants", "evaluation",
            "analysis", "demonstrations", "irl", "reward", "dagger"}
HALLWAY_SECTIONS = ("demonstrations", "irl", "reward", "dagger")  # the hallway analysis' stages
EXPERIMENT_FIELDS = {"name", "scenario", "description", "deviations", "algorithms", "seeds", "envs", "cpus_per_run"}


def _unknown(where: str, key: str, known) -> PlanError:
    close = difflib.get_close_matches(key, list(known), n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else f" (known: {', '.join(sorted(known))})"
    return PlanError(f"{where}: unknown field '{key}'{hint}")


def _table(data: dict, section: str, source: str) -> dict:
    value = data.get(section, {})
    if not isinstance(value, dict):
        raise PlanError(f"{source}: [{section}] must be a table")
    return value


def load(path: str | Path) -> Plan:
    """Reads and validates a plan file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
        data = tomllib.loads(text)
    except FileNotFoundError:
        raise PlanError(f"plan file not found: {path}") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as error:
        raise PlanError(f"{path} cannot be read as a plan: {error.__class__.__name__}") from None
    except tomllib.TOMLDecodeError as error:
        raise PlanError(f"{path}: not valid TOML: {error}") from None
    return from_mapping(data, str(path), text)


def from_text(text: str, source: str = "plan") -> Plan:
    """A plan from its TOML text (a plan a command writes itself, as twin report's)."""
    return from_mapping(tomllib.loads(text), source, text)


def from_mapping(data: dict[str, Any], source: str = "plan", text: str = "") -> Plan:
    for section in data:
        if section not in SECTIONS:
            close = difflib.get_close_matches(section, SECTIONS, n=1)
            hint = f" (did you mean [{close[0]}]?)" if close else f" (sections: {', '.join(sorted(SECTIONS))})"
            raise PlanError(f"{source}: unknown section [{section}]{hint}")
    experiment = _table(data, "experiment", source)
    for key in experiment:
        if key not in EXPERIMENT_FIELDS:
            raise _unknown(f"{source}: [experiment]", key, EXPERIMENT_FIELDS)
    where = f"{source}: field 'experiment."
    name = experiment.get("name")
    if not isinstance(name, str) or not name or "/" in name:
        raise PlanError(f"{where}name' must be a non-empty name without '/', got {name!r}")
    scenario = experiment.get("scenario")
    if scenario not in scenarios.names():
        raise PlanError(f"{where}scenario' must be one of {', '.join(scenarios.names())}, got {scenario!r}")
    cls = scenarios.get(scenario)
    task = cls.make_task()
    algorithms = experiment.get("algorithms")
    if not isinstance(algorithms, list) or not algorithms:
        raise PlanError(f"{where}algorithms' must be a non-empty list, e.g. {list(task.algorithms)}")
    trainable = tuple(task.algorithms)
    if scenario == "hallway" and _table(data, "analysis", source).get("kind") == "hallway":
        trainable += ("dqn",)  # on the plan's learned reward (policies.agents.dqn.sound)
    for algo in algorithms:
        if algo not in trainable:
            raise PlanError(f"{where}algorithms' holds {algo!r}; the {scenario} scenario trains "
                            f"{' or '.join(trainable)}")
    if len(set(algorithms)) != len(algorithms):
        raise PlanError(f"{where}algorithms' names an algorithm twice")
    seeds = experiment.get("seeds", 1)
    if isinstance(seeds, int) and not isinstance(seeds, bool):
        seeds = list(range(_whole(1, 100_000)(seeds, f"{where}seeds'")))
    if not isinstance(seeds, list) or not seeds:
        raise PlanError(f"{where}seeds' must be a count or a non-empty list of seeds, got {seeds!r}")
    seeds = [_whole(0, 2**31 - 1000)(s, f"{where}seeds'[{i}]") for i, s in enumerate(seeds)]
    if len(set(seeds)) != len(seeds):
        raise PlanError(f"{where}seeds' names a seed twice")
    deviations = experiment.get("deviations", [])
    if not isinstance(deviations, list) or not all(isinstance(d, str) for d in deviations):
        raise PlanError(f"{where}deviations' must be a list of sentences, got {deviations!r}")
    envs = _whole(1, 256)(experiment.get("envs", 1), f"{where}envs'")
    cpus = experiment.get("cpus_per_run", 1)
    if isinstance(cpus, bool) or not isinstance(cpus, (int, float)) or not 0 < cpus <= 1024:
        raise PlanError(f"{where}cpus_per_run' must be a positive number of CPUs, got {cpus!r}")

    budget = _table(data, "budget", source)
    for key in budget:
        if key not in algorithms:
            raise PlanError(f"{source}: field 'budget.{key}' is not one of the plan's algorithms "
                            f"({', '.join(algorithms)})")
    for algo in algorithms:
        if algo not in budget:
            raise PlanError(f"{source}: [budget] has no steps for {algo} (add {algo} = STEPS)")
        _whole(1, 10**10)(budget[algo], f"{source}: field 'budget.{algo}'")

    config_class = cls.config_class
    config_fields = {f.name for f in configuration.fields(config_class)}

    def config_value(key, value, where):
        if key not in config_fields:
            raise _unknown(where, key, config_fields)
        if key == "seed":
            raise PlanError(f"{where}: field 'seed' is the run's: list the seeds in [experiment] seeds")
        try:
            return getattr(configuration.replace(config_class(), **{key: value}), key)
        except configuration.ConfigError as error:
            raise PlanError(f"{where}: {error}") from None

    fixed_config = {k: config_value(k, v, f"{source}: [config]")
                    for k, v in _table(data, "config", source).items()}
    fixed_train: dict[str, Any] = {}
    for key, value in _table(data, "train", source).items():
        if key in algorithms and isinstance(value, dict):  # [train.sac]: options of one algorithm's runs
            for option, option_value in value.items():
                if option not in TRAIN_OPTIONS:
                    raise _unknown(f"{source}: [train.{key}]", option, TRAIN_OPTIONS)
                fixed_train.setdefault(key, {})[option] = TRAIN_OPTIONS[option](
                    option_value, f"{source}: field 'train.{key}.{option}'")
            continue
        if key not in TRAIN_OPTIONS:
            raise _unknown(f"{source}: [train]", key, TRAIN_OPTIONS)
        fixed_train[key] = TRAIN_OPTIONS[key](value, f"{source}: field 'train.{key}'")
    for algo in algorithms:
        for option in ("train_freq", "gradient_steps"):
            if algo != "sac" and option in {**fixed_train, **fixed_train.get(algo, {})}:
                raise PlanError(f"{source}: field 'train.{option}' is a SAC setting; put it under [train.sac]")

    curriculum = None
    table = _table(data, "curriculum", source)
    if table:
        until = _fraction(low_open=True)(table.get("until", 0.5), f"{source}: field 'curriculum.until'")
        overrides = {k: config_value(k, v, f"{source}: [curriculum]") for k, v in table.items() if k != "until"}
        if not overrides:
            raise PlanError(f"{source}: [curriculum] changes no configuration field")
        curriculum = {"until": until, "overrides": overrides}

    conditions: dict[str, list] = {}
    for key, values in _table(data, "conditions", source).items():
        where = f"{source}: field 'conditions.{key}'"
        if not isinstance(values, list):
            raise PlanError(f"{where} must be a list of values to sweep, got {values!r}")
        if not values:
            raise PlanError(f"{where} is an empty sweep: give it at least one value")
        if key in config_fields:
            checked = [config_value(key, v, f"{where}[{i}]") for i, v in enumerate(values)]
        elif key in TRAIN_OPTIONS:
            checked = [TRAIN_OPTIONS[key](v, f"{where}[{i}]") for i, v in enumerate(values)]
        else:
            raise _unknown(f"{source}: [conditions]", key, config_fields | set(TRAIN_OPTIONS))
        if len({json.dumps(v) for v in checked}) != len(checked):
            raise PlanError(f"{where} holds a value twice")
        conditions[key] = checked

    variants: dict[str, dict[str, Any]] = {}
    for variant, options in _table(data, "variants", source).items():
        where = f"{source}: field 'variants.{variant}'"
        if not isinstance(options, dict):
            raise PlanError(f"{where} must be a table of train options, e.g. {{intent = false}}, got {options!r}")
        if not variant or "/" in variant or "=" in variant:
            raise PlanError(f"{where}: a variant's name goes into folder names; it must not be empty or hold / or =")
        variants[variant] = {}
        for option, value in options.items():
            if option not in TRAIN_OPTIONS:
                raise _unknown(where, option, TRAIN_OPTIONS)
            if option in conditions:
                raise PlanError(f"{where} sets '{option}', which [conditions] sweeps")
            variants[variant][option] = TRAIN_OPTIONS[option](value, f"{where}.{option}")

    for option in ("train_freq", "gradient_steps"):
        if option in conditions and set(algorithms) != {"sac"}:
            raise PlanError(f"{source}: field 'conditions.{option}' is a SAC setting; this plan also trains "
                            f"{', '.join(a for a in algorithms if a != 'sac')}")
    evaluation = _table(data, "evaluation", source)
    for key in evaluation:
        if key not in ("final_fraction", "episodes", "baseline_episodes"):
            raise _unknown(f"{source}: [evaluation]", key, ["final_fraction", "episodes", "baseline_episodes"])
    final = _fraction(low_open=True)(evaluation.get("final_fraction", 0.1), f"{source}: field "
                                                                              f"'evaluation.final_fraction'")
    episodes = {key: _whole(1, 10_000)(evaluation[key], f"{source}: field 'evaluation.{key}'")
                for key in ("episodes", "baseline_episodes") if key in evaluation}
    analysis = _table(data, "analysis", source)
    for key in analysis:
        if key != "kind":
            raise _unknown(f"{source}: [analysis]", key, ["kind"])
    kind = analysis.get("kind", "learning")
    if kind not in ANALYSES:
        raise PlanError(f"{source}: field 'analysis.kind' must be one of {', '.join(ANALYSES)}, got {kind!r}")
    if kind == "centering" and scenario != "reaching":
        raise PlanError(f"{source}: the centering analysis is the reaching study's; this plan is {scenario}")
    if kind == "home" and scenario != "home":
        raise PlanError(f"{source}: the home analysis is the home study's; this plan is {scenario}")
    if kind == "hallway" and scenario != "hallway":
        raise PlanError(f"{source}: the hallway analysis is the hallway study's; this plan is {scenario}")
    if episodes and kind not in ("home", "hallway"):
        raise PlanError(f"{source}: fields 'evaluation.episodes' and 'evaluation.baseline_episodes' are read by the "
                        f"home and hallway analyses only; this plan's is {kind!r}")
    if "baseline_episodes" in episodes and kind == "hallway":
        raise PlanError(f"{source}: field 'evaluation.baseline_episodes': the hallway analysis plays every policy "
                        f"evaluation.episodes episodes, on the same seeds")
    study: dict[str, Any] = {}
    if kind == "hallway":
        study = _hallway_stages(data, source)
        if study["dagger"]["rounds"] and study["dagger"]["learner"] == "dqn" and "dqn" not in algorithms:
            raise PlanError(f"{source}: field 'dagger.learner': \"dqn\" trains on the plan's DQN budget; put \"dqn\" "
                            f"in experiment.algorithms")
    elif any(section in data for section in HALLWAY_SECTIONS):
        raise PlanError(f"{source}: [{next(s for s in HALLWAY_SECTIONS if s in data)}] is a stage of the hallway "
                        f"analysis; this plan's is {kind!r}")
    evaluation_episodes = {"home": {"episodes": 25, "baseline_episodes": 50, **episodes},
                           "hallway": {"episodes": 10, **episodes}}.get(kind, {})
    plan = Plan(name, scenario, str(experiment.get("description", "")), tuple(deviations), tuple(algorithms),
                tuple(seeds),
                {a: int(budget[a]) for a in algorithms}, envs, float(cpus), fixed_config, fixed_train, curriculum,
                conditions, final, kind, text, variants, evaluation_episodes, study)
    for run in plan.runs():
        if run.train.get("dagger_rounds"):  # twin train would refuse the run only once the plan is under way
            if not run.train.get("warm_start"):
                raise PlanError(f"{source}: run {run.name}: 'dagger_rounds' refines the clone of 'warm_start'; set "
                                f"warm_start = true")
            if not can_label(scenario):
                raise PlanError(f"{source}: run {run.name}: 'dagger_rounds' needs a scripted policy that labels "
                                f"states another driver reached; the {scenario} scenario's cannot (home's can)")
        if run.train.get("safe_from") == "clone" and not (run.train.get("safe_kl") and run.train.get("warm_start")):
            raise PlanError(f"{source}: run {run.name}: 'safe_from = \"clone\"' makes the warm start's clone the "
                            f"KL term's pi_safe; set safe_kl and warm_start = true")
        if run.train.get("history_of", "ticks") != "ticks" and not run.train.get("history"):
            raise PlanError(f"{source}: run {run.name}: 'history_of' says what the history's states are; set "
                            f"history to their number")
        warmup = run.train.get("critic_warmup", 0)
        if warmup and run.algo != "ppo":
            raise PlanError(f"{source}: run {run.name}: 'critic_warmup' holds PPO's policy still while its value "
                            f"learns; {run.algo.upper()} has no such phase")
        if warmup and warmup >= run.steps:
            raise PlanError(f"{source}: run {run.name}: 'critic_warmup' holds PPO's policy still for {warmup} of "
                            f"its {run.steps} steps; it needs a run longer than that")
        if warmup:
            rollout = ppo_rollout(scenarios.get(scenario).task.defaults["ppo"]["n_steps"], envs, run.steps)
            if warmup < rollout:
                raise PlanError(f"{source}: run {run.name}: 'critic_warmup' = {warmup} ends before PPO's first "
                                f"update, after one rollout of {rollout} decisions; ask for {rollout} or more")
    return plan
