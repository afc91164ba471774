"""Grid files: checked, expanded into cells in a fixed order, and the names that reach paths and
sbatch scripts kept to a safe alphabet."""

import math
import os
import re

import yaml

METHODS = ("ppo", "pporb", "ppos")
# Methods whose objective has an alpha; PPO has one cell whatever the grid's alphas.
METHODS_WITH_ALPHA = ("pporb", "ppos")
PRESETS = ("default", "paper")
GRID_KEYS = {
    "name", "description", "tasks", "methods", "seeds", "alphas", "presets", "configs",
    "budget", "threads", "num_envs", "epochs", "test_episodes", "checkpoint_every",
    "train_args",
}
# A grid's and a task's name become directory names, job names and parts of #SBATCH lines: no
# '/', no '..', no newline, no quote, nothing a shell or sbatch would read as syntax.
NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*\Z")
TASK_FILE_SUFFIX = ".yaml"


class GridError(Exception):
    """A grid, a results directory or a command line that cannot be used; the message names the
    file, the field and the value at fault."""


def check_name(value, where, field):
    """`value` as a name (see NAME), else a GridError naming `where` and `field`."""
    text = str(value)
    if not NAME.match(text):
        raise GridError("%s: %s %r is not a name: letters, digits, '_', '.' and '-', starting with "
                        "a letter or a digit" % (where, field, text))
    return text


def sanitized_name(text):
    """A file stem made into a name: other characters become '_', leading non-alphanumerics go;
    '' when nothing is left."""
    name = re.sub(r"[^A-Za-z0-9_.-]", "_", text)
    return re.sub(r"^[^A-Za-z0-9]+", "", name)


# ---------------------------------------------------------------------------------------------
# Where things are
# ---------------------------------------------------------------------------------------------

def source_root():
    """The package's root: the source tree (src/ppos/sweep/../../..) or an install's share/ppos
    (lib/python3/dist-packages/ppos/sweep/../../../../../share/ppos), else one on
    CMAKE_PREFIX_PATH."""
    parents = [os.path.dirname(os.path.abspath(__file__))]
    while len(parents) < 6:
        parents.append(os.path.dirname(parents[-1]))
    candidates = [parents[3], os.path.join(parents[5], "share", "ppos")]
    candidates += [os.path.join(p, "share", "ppos")
                   for p in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep) if p]
    for candidate in candidates:
        if os.path.isdir(os.path.join(candidate, "config", "sweep")):
            return candidate
    return candidates[0]


def preset_grid_path(name):
    """config/sweep/NAME.yaml of the package."""
    check_name(name, "--preset", "name")
    path = os.path.join(source_root(), "config", "sweep", name + ".yaml")
    if not os.path.isfile(path):
        known = sorted(f[:-5] for f in os.listdir(os.path.dirname(path)) if f.endswith(".yaml")) \
            if os.path.isdir(os.path.dirname(path)) else []
        raise GridError("no sweep preset '%s' (%s missing; presets: %s)"
                        % (name, path, ", ".join(known) or "none"))
    return path


# ---------------------------------------------------------------------------------------------
# The grid
# ---------------------------------------------------------------------------------------------

class Cell:
    """One training of the grid: what ppos_train is asked to run, and where."""

    def __init__(self, index, task, task_name, method, seed, alpha, preset, config, budget,
                 settings):
        self.index = index
        self.task = task            # what --task is given: a task name or a task file's path
        self.task_name = task_name  # the task's part of the cell name
        self.method = method
        self.seed = seed
        self.alpha = alpha          # "default", "auto" or a number as text
        self.preset = preset
        self.config = config        # absolute path of a YAML file, or None
        self.budget = budget        # total steps (the config's budget unit), or None: the config's
        self.settings = settings    # threads, num_envs, epochs, test_episodes, checkpoint_every, train_args
        self.name = cell_name(task_name, method, seed, alpha, preset, config)

    def spec(self):
        """What the cell is, as stored in cell.json and compared on every later run."""
        return {"name": self.name, "task": self.task, "method": self.method, "seed": self.seed,
                "alpha": self.alpha, "preset": self.preset, "config": self.config,
                "budget": self.budget, "settings": self.settings}

    def task_is_file(self):
        return self.task != self.task_name


def cell_name(task_name, method, seed, alpha, preset, config):
    """Task_method[_aALPHA][_paper][_CONFIG]_sSEED: the defaults leave their part out."""
    parts = [task_name, method]
    if alpha != "default" and method in METHODS_WITH_ALPHA:
        parts.append("a" + alpha)
    if preset != "default":
        parts.append(preset)
    if config:
        parts.append(sanitized_name(os.path.splitext(os.path.basename(config))[0]))
    parts.append("s%d" % seed)
    return "_".join(parts)


def _alpha_text(value, where):
    if isinstance(value, bool):
        raise GridError("%s: alpha %r is not default, auto or a number" % (where, value))
    if isinstance(value, (int, float)):
        if value < 0 or math.isnan(value) or math.isinf(value):
            raise GridError("%s: alpha %r must be a finite number >= 0" % (where, value))
        return "%g" % value
    text = str(value).strip()
    if text in ("default", "auto"):
        return text
    try:
        number = float(text)
    except ValueError:
        raise GridError("%s: alpha '%s' is not default, auto or a number" % (where, text))
    return _alpha_text(number, where)


def parse_seeds(value, where):
    """A list of seeds, an integer count (0..N-1) or a range "A-B" (both included)."""
    if isinstance(value, bool):
        raise GridError("%s: seeds must be a list, a count or a range A-B" % where)
    if isinstance(value, int):
        if value <= 0:
            raise GridError("%s: seeds count %d must be positive" % (where, value))
        return list(range(value))
    if isinstance(value, str):
        try:
            first, last = (int(x) for x in value.split("-"))
        except ValueError:
            raise GridError("%s: seeds '%s' is not a range A-B" % (where, value))
        if last < first or first < 0:
            raise GridError("%s: seeds range '%s' is empty or negative" % (where, value))
        return list(range(first, last + 1))
    if isinstance(value, list) and value and all(isinstance(s, int) and not isinstance(s, bool)
                                                 and s >= 0 for s in value):
        if len(set(value)) != len(value):
            raise GridError("%s: seeds %s repeat a seed" % (where, value))
        return list(value)
    raise GridError("%s: seeds must be a non-empty list of integers >= 0, a count or A-B" % where)


def _list(doc, key, default, where):
    value = doc.get(key, default)
    if not isinstance(value, list):
        value = [value]
    if not value:
        raise GridError("%s: '%s' is empty" % (where, key))
    return value


def _positive_or_none(doc, key, where):
    value = doc.get(key)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
        raise GridError("%s: '%s' must be a positive integer, got %r" % (where, key, value))
    return value


def _file_in_grid(value, base, where, field):
    """A file named by the grid, relative to the grid file's directory, as an absolute path."""
    full = value if os.path.isabs(value) else os.path.join(base, value)
    if not os.path.isfile(full):
        raise GridError("%s: %s file '%s' not found (%s)" % (where, field, value, full))
    return os.path.abspath(full)


def task_entry(value, base, where):
    """A task of the grid as (what --task is given, its name in cell names): a task name, or a
    task YAML file (ending in .yaml, relative to the grid file), given to ppos_train by its
    absolute path and named by its file stem."""
    if not isinstance(value, str):
        raise GridError("%s: tasks: %r is not a task name or a task file" % (where, value))
    if not value.endswith(TASK_FILE_SUFFIX):
        check_name(value, where, "task")
        return value, value
    path = _file_in_grid(value, base, where, "task")
    name = sanitized_name(os.path.splitext(os.path.basename(path))[0])
    if not name:
        raise GridError("%s: task file '%s' has no letter or digit in its name to name its cells"
                        % (where, value))
    return path, name


def budget_for(budget, task, where, name=None):
    """The budget of a task (keyed as the grid wrote it, or by its name for a task file): one
    number for all, or a map task -> steps with 'default'."""
    if budget is None:
        return None
    if isinstance(budget, dict):
        value = budget.get(task, budget.get(name, budget.get("default")))
    else:
        value = budget
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
        raise GridError("%s: budget of %s must be a positive integer, got %r" % (where, task, value))
    return value


class Grid:
    """A grid file, checked and expanded into its cells (in a fixed order: tasks, methods,
    alphas, presets, configs, seeds), so that cell I is the same cell for every process."""

    def __init__(self, doc, path):
        where = path
        if not isinstance(doc, dict):
            raise GridError("%s: a grid is a YAML mapping" % where)
        unknown = sorted(set(map(str, doc)) - GRID_KEYS)
        if unknown:
            raise GridError("%s: unknown key(s) %s (known: %s)"
                            % (where, ", ".join(map(repr, unknown)), ", ".join(sorted(GRID_KEYS))))
        self.path = path
        if doc.get("name") is not None:
            self.name = check_name(doc["name"], where, "name")
        else:
            stem = os.path.splitext(os.path.basename(path))[0]
            self.name = check_name(stem, where + " (no 'name': the file's)", "name")
        tasks = _list(doc, "tasks", None, where)
        if tasks == [None]:
            raise GridError("%s: 'tasks' is missing" % where)
        base = os.path.dirname(os.path.abspath(path))
        task_entries = [task_entry(t, base, where) for t in tasks]
        methods = _list(doc, "methods", list(METHODS), where)
        for m in methods:
            if m not in METHODS:
                raise GridError("%s: method '%s' is not one of %s" % (where, m, ", ".join(METHODS)))
        seeds = parse_seeds(doc.get("seeds", [0]), where)
        alphas = [_alpha_text(a, where) for a in _list(doc, "alphas", ["default"], where)]
        presets = _list(doc, "presets", ["default"], where)
        for p in presets:
            if p not in PRESETS:
                raise GridError("%s: preset '%s' is not one of %s" % (where, p, ", ".join(PRESETS)))
        configs = [None if c is None else _file_in_grid(str(c), base, where, "config")
                   for c in _list(doc, "configs", [None], where)]
        budget = doc.get("budget")
        if isinstance(budget, dict):
            # A task file's budget may be keyed by its name or its path as written; the path is
            # stored resolved, so that OUT/grid.yaml expands to the same cells from anywhere.
            resolved = {written: task for written, (task, _) in zip(tasks, task_entries)}
            budget = {resolved.get(key, key): value for key, value in budget.items()}
            known = {"default"} | {t for t, _ in task_entries} | {n for _, n in task_entries}
            for key in budget:
                if key not in known:
                    raise GridError("%s: budget for '%s', which is not among the tasks" % (where, key))
        self.settings = {key: _positive_or_none(doc, key, where)
                         for key in ("threads", "num_envs", "epochs", "test_episodes",
                                     "checkpoint_every")}
        if self.settings["threads"] is None:
            self.settings["threads"] = 1
        train_args = doc.get("train_args", [])
        if not isinstance(train_args, list) or not all(isinstance(a, str) for a in train_args):
            raise GridError("%s: train_args must be a list of strings" % where)
        self.settings["train_args"] = train_args
        self.document = {"name": self.name, "tasks": [task for task, _ in task_entries], "methods": methods, "seeds": seeds,
                         "alphas": alphas, "presets": presets, "configs": configs,
                         "budget": budget}
        self.document.update(self.settings)
        self.cells = []
        for task, task_name in task_entries:
            task_budget = budget_for(budget, task, where, task_name)
            for method in methods:
                # PPO has no alpha: one alpha column, not one per alpha of the grid.
                method_alphas = alphas if method in METHODS_WITH_ALPHA else ["default"]
                for alpha in method_alphas:
                    for preset in presets:
                        for config in configs:
                            for seed in seeds:
                                self.cells.append(Cell(len(self.cells), task, task_name, method,
                                                       seed, alpha, preset, config, task_budget,
                                                       self.settings))
        names = [c.name for c in self.cells]
        if len(set(names)) != len(names):
            raise GridError("%s: two cells share a name (tasks or configs with the same file "
                            "name?)" % where)


def load_grid(path):
    """The grid of a YAML file, checked and expanded."""
    try:
        with open(path) as f:
            doc = yaml.safe_load(f)
    except OSError as e:
        raise GridError("cannot read grid file %s: %s" % (path, e.strerror))
    except yaml.YAMLError as e:
        raise GridError("%s: not YAML: %s" % (path, e))
    return Grid(doc, path)


# ---------------------------------------------------------------------------------------------
# Parts of a grid, and the results directory it owns
# ---------------------------------------------------------------------------------------------

ONLY_FIELDS = ("task", "method", "seed", "alpha", "preset")


def parse_only(specs):
    """--only FIELD=V1,V2 (repeatable) as {field: set of values as text}; seeds also as A-B."""
    selection = {}
    for spec in specs:
        field, sep, values = spec.partition("=")
        if not sep or field not in ONLY_FIELDS or not values:
            raise GridError("--only %s: expected FIELD=VALUE[,VALUE...] with FIELD one of %s"
                            % (spec, ", ".join(ONLY_FIELDS)))
        chosen = selection.setdefault(field, set())
        for value in values.split(","):
            if field == "seed" and "-" in value:
                chosen.update(str(s) for s in parse_seeds(value, "--only " + spec))
            else:
                chosen.add(value)
    return selection


def parse_order(spec):
    """--order FIELD[,FIELD...] as a list of fields (each one of ONLY_FIELDS, once)."""
    fields = spec.split(",")
    if not all(f in ONLY_FIELDS for f in fields) or len(set(fields)) != len(fields):
        raise GridError("--order %s: expected FIELD[,FIELD...], each once, with FIELD one of %s"
                        % (spec, ", ".join(ONLY_FIELDS)))
    return fields


def ordered_cells(cells, fields):
    """`cells` sorted by their values of `fields` in turn, each field's values ranked in the order
    `cells` first show them (seeds ascending, tasks and methods as the grid lists them); cells
    alike in every field keep their order. `--order seed` runs every selected task and method to
    a seed before any starts the next seed: breadth first, as a grid that grows by seeds wants,
    with no core left idle between the seeds as separate sweeps would leave it."""
    ranks = {field: {} for field in fields}
    for cell in cells:
        for field in fields:
            ranks[field].setdefault(_value(cell, field), len(ranks[field]))
    return sorted(cells, key=lambda c: tuple(ranks[f][_value(c, f)] for f in fields))


def _value(cell, field):
    return cell.task_name if field == "task" else str(getattr(cell, field))


def _matches(cell, field, values):
    # A task file is selected by its name (the cell names') or by the path the grid resolved.
    if field == "task":
        return cell.task_name in values or cell.task in values
    return str(getattr(cell, field)) in values


def selected_cells(grid, selection):
    """The cells of `grid` that match every field of `selection` (all cells when it is empty).
    A selection that matches nothing is an error: it is a typo more often than a wish."""
    cells = [c for c in grid.cells
             if all(_matches(c, field, values) for field, values in selection.items())]
    if not cells:
        raise GridError("--only %s matches no cell of %s" % (
            " ".join("%s=%s" % (f, ",".join(sorted(v))) for f, v in sorted(selection.items())),
            grid.name))
    return cells


def prepare_out(grid, out):
    """OUT/grid.yaml is the expanded grid the results belong to: written on the first run,
    compared on every later one (a changed grid gets another directory)."""
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "grid.yaml")
    if os.path.isfile(path):
        with open(path) as f:
            stored = yaml.safe_load(f)
        if stored != grid.document:
            raise GridError("%s holds the results of another grid than %s (compare %s); use "
                            "another --out" % (out, grid.path, path))
    else:
        tmp = path + ".tmp.%d" % os.getpid()
        with open(tmp, "w") as f:
            f.write("# The grid these results belong to, as ppos_sweep expanded %s.\n" % grid.path)
            yaml.safe_dump(grid.document, f, default_flow_style=None, sort_keys=True)
        # Two sweeps starting together: the first rename wins, and both wrote the same grid.
        os.replace(tmp, path)
    return path
