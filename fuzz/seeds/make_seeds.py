#!/usr/bin/env python3
"""Writes the seed inputs of the `fmi_calls` fuzz target into fuzz/seeds/fmi_calls/.

Each seed is a short program in the target's byte format (see fuzz_targets/fmi_calls.rs and
fmi_calls/*.rs: one opcode byte, then that call's argument bytes), of FMI 2.0 calls, FMI 3.0
calls, or both on instances side by side, so that libFuzzer starts from complete
lifecycles instead of having to discover them. Any bytes are a valid input, so a change of
the format only makes these seeds less useful, never invalid. Run it from anywhere.
"""
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fmi_calls")

# Value references (src/variables.rs, the vr column).
CONTROLLER, C1, STEP_SIZE, INPUT_VD, X, XE_MAX, SETTLED, GUARD_STEPS = 1, 7, 40, 43, 47, 62, 74, 76
TIME, ACTUATOR_SATURATION, TAU1 = 0, 42, 60


TRACKING, CONTROLLER_FMU, PLANT_FMU = 0, 4, 5  # the GUID choices of each FMU


def instantiate(slot, name=0, fmu_type=0, guid=0, callbacks=0, logging=1):
    return [0, slot, name, fmu_type, guid, callbacks, logging]


def setup(slot, stop=80.0):
    # tolerance undefined, tolerance 0.0, start 0.0, stop = start + u16 / 100
    return [2, slot, 0, 3, 3, 1, 1, *struct.pack("<H", int(stop * 100))]


def lifecycle(slot, which):  # 0 enter, 1 exit, 2 terminate, 3 reset
    return [3, slot, which]


def initialize(slot, stop=80.0):
    return setup(slot, stop) + lifecycle(slot, 0) + lifecycle(slot, 1)


def do_step(slot, h_choice=2, h_raw=0):  # 2: h = 1.0, 3: h = u16 / 1000
    tail = list(struct.pack("<H", h_raw)) if h_choice == 3 else []
    return [13, slot, 2, h_choice, *tail, 0]


def get_real(slot, vrs):
    return [6, slot, len(vrs), *vrs, 2, 1]


def set_real_raw(slot, vr, value):
    return [7, slot, 1, vr, 2, 1, 8, *struct.pack("<d", value)]


def set_integer(slot, vr, value):
    return [9, slot, 1, vr, 2, 1, 1, value]


def get_state(slot):
    return [15, slot, 1, 1]


def own_state(op, slot):
    return [op, slot, 3]


def serialize(slot):
    return [18, slot, 3, 1, 3]


def deserialize(slot, mutation=(7,)):
    return [19, slot, 1, 0, *mutation, 1, 1]


def plausible(x):  # a kind_inputs value: (u16 / 32768 - 1) * 2
    return [0, *struct.pack("<H", round((x / 2.0 + 1.0) * 32768))]


def kind_inputs(slot, values, mask=0xFF, verify=1):  # the FMU's Real inputs, in table order
    return [24, slot, mask] + [b for x in values for b in plausible(x)] + [verify]


def checked_roundtrip(slot, other):  # other: the FMU the bytes must not restore into
    return [25, slot, other]


def status(slot, kind, which):
    return [20, slot, kind + 1, 1, which]


def debug_logging(slot, categories):
    return [21, slot, 1, len(categories), *categories, 1]


# FMI 3.0 calls (fmi_calls/fmi3.rs); the state calls above serve both versions.
def me(slot, op, n=0, reals=(), tail=()):  # a Model Exchange call (fmi_calls/model_exchange.rs)
    values = []
    for r in reals:  # u16 / 1000
        values += [10, *struct.pack("<H", int(r * 1000))]
    values += [3] * (n - len(reals))  # the n states' values are read whatever the call: 0.0
    return [24, 0, slot, n, *values, op, *tail]


ME_SET_TIME, ME_SET_STATES, ME_STATES, ME_DERIVATIVES, ME_EVENT, ME_CONTINUOUS = 0, 1, 3, 4, 7, 8
ME_COMPLETED, ME_UPDATE, ME_DIRECTIONAL = 9, 10, 11


def instantiate3(slot, name=0, token=0, event_mode=2, required=1, logger=1):
    # name, token, resource path, visible, loggingOn, eventModeUsed, earlyReturnAllowed,
    # required intermediate variables (1: none), their pointer, logger
    guid = [0] if token == 2 else []  # token choice 2: the FMI 2.0 GUID of WmrTracking
    tail = [0, 1] if required == 0 else []
    return [26, slot, name, token, *guid, 1, 0, 1, event_mode, 0, required, *tail, 0, logger]


def enter3(slot, stop=80.0, tolerance=(0, 3)):  # tolerance (defined, real choice)
    return [27, slot, *tolerance, 3, 1, 1, *struct.pack("<H", int(stop * 100))]


def lifecycle3(slot, which):  # 0 exit, 1 terminate, 2 reset
    return [28, slot, which]


def initialize3(slot, stop=80.0):
    return enter3(slot, stop) + lifecycle3(slot, 0)


def do_step3(slot, h_choice=2, h_raw=0, nulls=None):  # 2: h = 1.0, 3: h = u16 / 1000
    tail = list(struct.pack("<H", h_raw)) if h_choice == 3 else []
    outs = [1] if nulls is None else [0, nulls]
    return [29, slot, 2, h_choice, *tail, 0, *outs]


def get_float64(slot, vrs, n_values=None):
    n_choice = 2 if n_values is None else n_values  # 0: one more, 1: one less
    return [31, slot, len(vrs), *vrs, 2, n_choice, 1]


# verify 0: check that a refused setter stores nothing; read_back 0: read the values back
# (an Error where getters are not allowed, e.g. in Instantiated).
def set_float64(slot, vr, value, verify=0, read_back=1):
    return [32, slot, 1, vr, 2, 2, 1, 8, *struct.pack("<d", value), verify, read_back]


def set_int64(slot, vr, value, verify=0, read_back=1):
    return [34, slot, 1, vr, 2, 2, 1, 1, 1, value, verify, read_back]


def set_boolean3(slot, vr, value, verify=0, read_back=1):
    return [35, slot, 1, vr, 2, 2, 1, 1, 0, value, verify, read_back]


def inputs3(slot, values, mask=0xFF, verify=0, read_back=1):
    return [39, slot, mask] + [b for x in values for b in plausible(x)] + [verify, read_back]


def table_text(kind=7, rows=10, columns=3, separator=1, span=80.01, header=1):
    # strings' random table: kind 7 valid (0 times not increasing, 2 a bad number, ...);
    # each row takes four bytes (vd, wd and the two slopes: 80, 168, 128 = 0.2, 0.1, 0, 0)
    head = [kind, rows - 2, 1 if columns == 5 else 0, separator]
    return head + [*struct.pack("<H", round((span - 0.01) * 100)), header] + [80, 168, 128, 128] * rows


# fmi2SetString of reference.table, then (read_back 1) fmi2GetString, then source = table;
# reading back is an Error in Instantiated.
def set_table(slot, text, read_back=0, source=1):
    return [12, slot, 1, 1, 1, *text, read_back, source]


# The same through fmi3SetString (a slot of FMI 3.0); here read_back 0 reads back.
def set_table3(slot, text, read_back=1, source=1):
    return [12, slot, 1, 0, 2, 2, 1, 1, 1, *text, read_back, source]


SEEDS = {
    "lifecycle_states": instantiate(0)
    + initialize(0)
    + do_step(0) * 3
    + get_real(0, [X, XE_MAX, 20, 99])
    + get_state(0)
    + serialize(0)
    + do_step(0)
    + own_state(16, 0)
    + do_step(0)
    + instantiate(1, name=1, fmu_type=1, guid=1, callbacks=1, logging=0)
    + deserialize(1)
    + own_state(16, 1)
    + do_step(1)
    + deserialize(1, (2, 0x70, 0x00, 0, 0xFF))
    + lifecycle(1, 3)
    + instantiate(2)
    + [23, 2, 0, 0, 1, 0x80, 0x00, 0, 1, 1, 1]
    + status(0, 2, 1)
    + status(0, 3, 3)
    + debug_logging(0, [4, 5])
    + [7, 0, 1, INPUT_VD, 2, 1, 10, 0x10, 0x00]
    + lifecycle(0, 2)
    + lifecycle(0, 3)
    + [1, 0, 1, 1],
    "divergence": instantiate(0)
    + set_integer(0, CONTROLLER, 1)
    + set_real_raw(0, C1, 1e9)
    + initialize(0)
    + do_step(0, 3, 10000)
    + status(0, 3, 3)
    + status(0, 2, 1)
    + get_real(0, [X, SETTLED, GUARD_STEPS])
    + get_state(0)
    + serialize(0)
    + lifecycle(0, 2)
    + lifecycle(0, 3)
    + deserialize(0)
    + own_state(16, 0),
    # A controller and a plant in a loop, a closed loop beside them: their inputs, states
    # checked across kinds, bytes of one kind offered to another, a relabelled forgery.
    "split_kinds": instantiate(0, guid=CONTROLLER_FMU)
    + instantiate(1, guid=PLANT_FMU)
    + instantiate(2, guid=TRACKING)
    + kind_inputs(0, [0.2, 0.1, 0.0, 0.0, -0.5, -0.5, -0.7, 0.0, 0.0], verify=0)
    + initialize(0)
    + initialize(1)
    + initialize(2)
    + checked_roundtrip(0, 2)
    + kind_inputs(1, [0.3, -0.2])
    + do_step(1, 3, 10)
    + do_step(0, 3, 10)
    + kind_inputs(0, [0.2, 0.1, 0.0, 0.0, -0.49, -0.5, -0.69, 0.01, 0.0])
    + checked_roundtrip(1, 0)
    + checked_roundtrip(2, 1)
    + kind_inputs(0, [0.0] * 7 + [1.6, 0.0])
    + lifecycle(0, 3)
    + get_state(1)
    + serialize(1)
    + deserialize(0)
    + deserialize(1)
    + [23, 0, 0, 0, 0, 0x10, 0x00, 0x07, 0, 1, 1]
    + kind_inputs(1, [1.99, -1.99])
    + do_step(1)
    + checked_roundtrip(1, 2),
    "bad_calls": instantiate(0, guid=2)
    + instantiate(0, fmu_type=2)
    + instantiate(0, name=3)
    + instantiate(0, callbacks=2)
    + instantiate(0, name=5, logging=1)
    + [6, 0, 3, 1, 2, 3, 0, 1]
    + [7, 0, 2, STEP_SIZE, 200, 2, 1, 0, 1]
    + [12, 0, 1, X, 2, 1, 1]
    + [21, 0, 1, 2, 8, 6, 1]
    + [21, 0, 1, 3, 1, 2, 3, 0]
    + [22, 0, 3]
    + [22, 4, 5]
    + do_step(0)
    + lifecycle(0, 3)
    + initialize(0, 5.0)
    + do_step(0, 3, 9000),
    # An FMI 3.0 run beside an FMI 2.0 one: states saved, restored, serialised into a fresh
    # FMI 3.0 instance and offered to the FMI 2.0 one (refused), the round trip checked.
    "fmi3_lifecycle_states": instantiate3(0)
    + initialize3(0)
    + do_step3(0) * 3
    + get_float64(0, [X, XE_MAX, TIME, 20])
    + get_state(0)
    + serialize(0)
    + do_step3(0)
    + own_state(16, 0)
    + do_step3(0)
    + instantiate3(1, name=1, token=1)
    + deserialize(1)
    + own_state(16, 1)
    + do_step3(1)
    + instantiate(2)
    + deserialize(2)
    + initialize(2)
    + do_step(2)
    + get_state(2)
    + serialize(2)
    + deserialize(1)
    + checked_roundtrip(0, 1)
    + checked_roundtrip(2, 0)
    + [38, 0, 1, 2, 4, 5, 1]
    + lifecycle3(0, 1)
    + lifecycle3(0, 2)
    + [1, 0, 1, 1],
    "fmi3_divergence": instantiate3(0)
    + set_int64(0, CONTROLLER, 1)
    + set_float64(0, C1, 1e9)
    + set_boolean3(0, ACTUATOR_SATURATION, 0)
    + initialize3(0)
    + do_step3(0, 3, 10000)
    + get_float64(0, [X, TIME])
    + get_state(0)
    + serialize(0)
    + lifecycle3(0, 1)
    + lifecycle3(0, 2)
    + deserialize(0)
    + own_state(16, 0)
    + do_step3(0),
    # FMI 3.0 controller and FMI 2.0 plant in a loop, an FMI 3.0 closed loop beside them.
    "fmi3_split_mixed": instantiate3(0, token=CONTROLLER_FMU)
    + instantiate(1, guid=PLANT_FMU)
    + instantiate3(2, token=TRACKING)
    + inputs3(0, [0.2, 0.1, 0.0, 0.0, -0.5, -0.5, -0.7, 0.0, 0.0], verify=1)
    + initialize3(0)
    + initialize(1)
    + initialize3(2)
    + checked_roundtrip(0, 2)
    + kind_inputs(1, [0.3, -0.2])
    + do_step(1, 3, 10)
    + do_step3(0, 3, 10)
    + inputs3(0, [0.2, 0.1, 0.0, 0.0, -0.49, -0.5, -0.69, 0.01, 0.0], read_back=0)
    + inputs3(0, [0.0] * 7 + [1.6, 0.0])
    + checked_roundtrip(1, 0)
    + checked_roundtrip(2, 1)
    + get_state(1)
    + serialize(1)
    + deserialize(0)
    + lifecycle3(0, 2)
    + do_step3(2, 3, 250),
    "fmi3_bad_calls": instantiate3(0, token=2)
    + instantiate3(0, event_mode=0)
    + instantiate3(0, required=0)
    + instantiate3(0, name=3)
    + instantiate3(0, logger=0)
    + lifecycle3(0, 1)
    + instantiate3(0)
    + get_float64(0, [X, 200])
    + get_float64(0, [X], n_values=0)
    + set_float64(0, STEP_SIZE, float("nan"))
    + lifecycle3(0, 2)
    + set_int64(0, CONTROLLER, 9)
    + lifecycle3(0, 2)
    + enter3(0, tolerance=(1, 0))
    + lifecycle3(0, 2)
    + initialize3(0, 5.0)
    + do_step3(0, nulls=0x04)
    + lifecycle3(0, 2)
    + initialize3(0, 5.0)
    + [36, 0, 3, 1, X]
    + [37, 0, 0]
    + [37, 0, 200]
    + [33, 0, 1, TAU1, 2, 2, 1, 1, 1, 3, 1]
    + do_step3(0, 3, 9000),
    # Model Exchange: an FMI 2.0 plant and an FMI 3.0 closed loop (made by the Model Exchange
    # op on an empty slot), each through events, continuous time and a few steps by hand.
    "model_exchange": instantiate(0, fmu_type=2, guid=PLANT_FMU)
    + initialize(0)
    + me(0, ME_UPDATE)
    + me(0, ME_CONTINUOUS)
    + me(0, ME_STATES, 5)
    + me(0, ME_DERIVATIVES, 5)
    + me(0, ME_SET_STATES, 5, (0.1, 0.2, 0.3, 0.4, 0.5))
    + me(0, ME_SET_TIME, 0, (), (10, 10, 0))
    + me(0, ME_COMPLETED)
    + me(0, ME_DIRECTIONAL, 2, (1.0, 0.5), (93, 47, 60, 61))
    + get_state(0)
    + serialize(0)
    + checked_roundtrip(0, 1)
    + [24, 0, 1, 0]  # slot 1 empty: fmi3InstantiateModelExchange of WmrTracking
    + enter3(1)
    + lifecycle3(1, 0)
    + me(1, ME_UPDATE)
    + me(1, ME_CONTINUOUS)
    + me(1, ME_SET_TIME, 0, (), (10, 10, 0))
    + me(1, ME_EVENT)
    + me(1, ME_UPDATE)
    + me(1, ME_STATES, 5),
    "table_reference": instantiate(0)
    + setup(0)
    + lifecycle(0, 0)
    + set_table(0, table_text(), read_back=1)
    + lifecycle(0, 1)
    + do_step(0) * 3
    + get_state(0)
    + serialize(0)
    + do_step(0)
    + checked_roundtrip(0, 1)
    + instantiate(2, guid=CONTROLLER_FMU)
    + set_table(2, table_text(columns=5, separator=2))
    + initialize(2)
    + do_step(2) * 2
    + instantiate(3)
    + set_table(3, table_text(kind=0))
    + initialize(3)
    + instantiate3(1)
    + set_table3(1, table_text(header=0))
    + initialize3(1)
    + do_step3(1) * 2
    + lifecycle3(1, 2)
    + set_table3(1, table_text(kind=4))
    + initialize3(1),
}

os.makedirs(OUT, exist_ok=True)
for name, program in SEEDS.items():
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(bytes(program))
