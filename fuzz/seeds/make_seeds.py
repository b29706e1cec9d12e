#!/usr/bin/env python3
"""Writes the seed inputs of the `fmi2_calls` fuzz target into fuzz/seeds/fmi2_calls/.

Each seed is a short program in the target's byte format (see fuzz_targets/fmi2_calls.rs:
one opcode byte, then that call's argument bytes), so that libFuzzer starts from complete
lifecycles instead of having to discover them. Any bytes are a valid input, so a change of
the format only makes these seeds less useful, never invalid. Run it from anywhere.
"""
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fmi2_calls")

# Value references (src/variables.rs, the vr column).
CONTROLLER, C1, STEP_SIZE, INPUT_VD, X, XE_MAX, SETTLED, GUARD_STEPS = 1, 7, 40, 43, 47, 62, 74, 76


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
}

os.makedirs(OUT, exist_ok=True)
for name, program in SEEDS.items():
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(bytes(program))
