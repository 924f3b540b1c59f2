#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""What a run's analysis needs from its config: the one-way delays, the contact geometry per
axis (a spring wall's position, or none: free space, or a MuJoCo world whose contacts are the
model's geoms) and each axis's units (a revolute joint is in rad and N m, a prismatic one or a
linear axis in m and N). metrics.py and plot.py take ``--config FILE [--set K=V ...]`` and use
it, so that an arm run is not measured against the paper's delay and wall.

The config is read as the project's loader reads it, for these keys only (the loader itself
checks the rest): ``--set`` applies ``a.b.c=value`` (value parsed as YAML) before anything is
read, relative model paths are relative to the YAML file. Errors are ``ConfigProblem`` with one
line naming the file and the key.
"""
import os
import xml.etree.ElementTree as ET

import yaml

MAX_CONFIG_BYTES = 1 << 20  # as the loader (kMaxConfigBytes)
MAX_MODEL_BYTES = 16 << 20  # as the MuJoCo device (kMaxModelFileBytes)


class ConfigProblem(Exception):
    pass


def _read_bounded(path, limit, what):
    try:
        st = os.stat(path)
    except OSError as e:
        raise ConfigProblem("%s: cannot open %s: %s" % (path, what, e.strerror))
    if not os.path.isfile(path):
        raise ConfigProblem("%s: %s is not a regular file" % (path, what))
    if st.st_size > limit:
        raise ConfigProblem("%s: %s is %d bytes, more than %d" % (path, what, st.st_size, limit))
    with open(path, "rb") as f:
        return f.read()


def apply_set(doc, text, path):
    """``a.b.c=value`` into ``doc`` (maps created on the way), as the loader's --set."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise ConfigProblem("%s: --set: expected key.path=value, got '%s'" % (path, text))
    parts = key.split(".")
    node = doc
    for p in parts[:-1]:
        if not isinstance(node.get(p), dict):
            node[p] = {}
        node = node[p]
    try:
        node[parts[-1]] = yaml.safe_load(value)
    except yaml.YAMLError as e:
        raise ConfigProblem("%s: --set %s: not YAML: %s" % (path, key, str(e).splitlines()[0]))
    return doc


def load(path, sets=()):
    text = _read_bounded(path, MAX_CONFIG_BYTES, "the config")
    try:
        doc = yaml.safe_load(text) or {}
    except yaml.YAMLError as e:
        raise ConfigProblem("%s: YAML syntax error: %s" % (path, str(e).splitlines()[0]))
    if not isinstance(doc, dict):
        raise ConfigProblem("%s: expected a map of keys" % path)
    for s in sets:
        apply_set(doc, s, path)
    return doc


def _number(v, path, key):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ConfigProblem("%s: %s: expected a number, got %r" % (path, key, v))
    return float(v)


def _per_axis(v, axes, path, key):
    """A per-axis value (a scalar, or a list of ``axes`` values) as a list."""
    if isinstance(v, list):
        if len(v) != axes:
            raise ConfigProblem("%s: %s: expected %d entries (one per axis), got %d"
                                % (path, key, axes, len(v)))
        return v
    return [v] * axes


def joint_types(model_path, axes):
    """'hinge' or 'slide' per joint of an MJCF model, in the model's order."""
    try:
        root = ET.fromstring(_read_bounded(model_path, MAX_MODEL_BYTES, "the MJCF model"))
    except ET.ParseError as e:
        raise ConfigProblem("%s: not an MJCF file: %s" % (model_path, e))
    # The model's joints, not the <default> classes' templates (those are in <default> only).
    world = root.find("worldbody")
    types = [j.get("type", "hinge") for j in world.iter("joint")] if world is not None else []
    if len(types) != axes:
        raise ConfigProblem("%s: has %d joints, the config's axes is %d"
                            % (model_path, len(types), axes))
    return types


def units_of(kind):
    if kind == "hinge":
        return {"position": "rad", "velocity": "rad/s", "force": "N m"}
    return {"position": "m", "velocity": "m/s", "force": "N"}


def add_arguments(parser):
    """The scripts' --config and --set (metrics.py, plot.py)."""
    parser.add_argument("--config", metavar="YAML",
                        help="the run's config: the delay, each axis's wall (or none) and "
                        "units come from it (run_config.py)")
    parser.add_argument("--set", action="append", default=[], metavar="K=V",
                        help="an override the run was given (as teleop_sim's --set)")


def from_arguments(args):
    """run_parameters of --config and its --set, or None without --config; ConfigProblem for a
    bad config or a --set without --config."""
    if args.config:
        return run_parameters(args.config, args.set)
    if args.set:
        raise ConfigProblem("--set needs --config")
    return None


def run_parameters(path, sets=()):
    """{delay_s, delay_slave_to_master_s, axes, walls_m (per axis: a number or None),
    contact (per axis: 'spring_wall', 'free_space' or 'model'), units (per axis)}."""
    doc = load(path, sets)
    base = os.path.dirname(os.path.abspath(path))
    link = doc.get("link") or {}
    if not isinstance(link, dict):
        raise ConfigProblem("%s: link: expected a map" % path)
    m2s = _number(link.get("delay_master_to_slave_s"), path, "link.delay_master_to_slave_s")
    s2m = _number(link.get("delay_slave_to_master_s"), path, "link.delay_slave_to_master_s")
    axes = doc.get("axes")
    if isinstance(axes, bool) or not isinstance(axes, int) or not 1 <= axes <= 6:
        raise ConfigProblem("%s: axes: expected 1 to 6, got %r" % (path, axes))
    slave = doc.get("slave") or {}
    device = slave.get("device") or {}
    dynamics = slave.get("dynamics") or {}
    walls, contact = [None] * axes, ["free_space"] * axes
    model = None
    if device.get("driver") == "mujoco":
        contact = ["model"] * axes  # the world is the model's geoms: no wall to measure against
        model = device.get("model")
    else:
        env = slave.get("environment")
        maps = env if isinstance(env, list) else [env] * axes
        if len(maps) != axes:
            raise ConfigProblem("%s: slave.environment: expected %d maps" % (path, axes))
        for k, e in enumerate(maps):
            e = e or {}
            if e.get("type") == "spring_wall":
                w = _per_axis(e.get("wall_position_m"), axes, path,
                              "slave.environment.wall_position_m")[k]
                walls[k] = _number(w, path, "slave.environment.wall_position_m")
                contact[k] = "spring_wall"
    if dynamics.get("model") == "rigid_body":
        model = dynamics.get("mjcf") or model
    if model is not None:
        if not isinstance(model, str) or not model:
            raise ConfigProblem("%s: slave model: expected a file name" % path)
        kinds = joint_types(os.path.join(base, model), axes)
    else:
        kinds = ["linear"] * axes
    return {
        "config": path,
        "delay_s": m2s,
        "delay_slave_to_master_s": s2m,
        "axes": axes,
        "walls_m": walls,
        "contact": contact,
        "joint_types": kinds,
        "units": [units_of(k) for k in kinds],
    }


def task_space_parameters(path, sets=()):
    """{force_scale, delay_s (slave -> master), box_min_m, box_max_m, box_soft_m} of a task-space config
    (its `task_space.mapping`, the loader's defaults where a key is absent); ConfigProblem if it
    has no task_space section."""
    doc = load(path, sets)
    ts = doc.get("task_space")
    if not isinstance(ts, dict):
        raise ConfigProblem("%s: task_space: not a task-space config" % path)
    mapping = ts.get("mapping") or {}
    if not isinstance(mapping, dict):
        raise ConfigProblem("%s: task_space.mapping: expected a map" % path)
    link = doc.get("link") or {}
    s2m = _number(link.get("delay_slave_to_master_s"), path, "link.delay_slave_to_master_s")
    force_scale = _number(mapping.get("force_scale", 1.0), path, "task_space.mapping.force_scale")
    box = mapping.get("workspace") or {}

    def corner(key, fallback):
        v = box.get(key, [fallback] * 3)
        if not isinstance(v, list) or len(v) != 3:
            raise ConfigProblem("%s: task_space.mapping.workspace.%s: expected 3 numbers"
                                % (path, key))
        return [_number(x, path, "task_space.mapping.workspace." + key) for x in v]

    soft = _number(box.get("soft_m", 0.0), path, "task_space.mapping.workspace.soft_m")
    return {"force_scale": force_scale, "delay_s": s2m, "box_soft_m": soft,
            "box_min_m": corner("min_m", -1e3), "box_max_m": corner("max_m", 1e3)}
