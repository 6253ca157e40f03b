"""Robots from TOML: the arm and planar chains, and every validation error naming the key."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import jointlab as jl
from jointlab.errors import ConfigError
from jointlab.models.chain import PlanarChain
from jointlab.models.robot_file import load_robot
from jointlab.thesis.leg import thesis_leg

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

ARM = """
[arm]
link_mass = 1.0
link_inertia = 0.03
com_distance = 0.15
length = 0.3
"""

LINK = """
[[link]]
mass = 2.0
inertia = 0.1
length = 0.4
com = 0.2
"""


def write(tmp_path: Path, text: str, name: str = "robot.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_example_arm_is_the_thesis_arm():
    assert load_robot(EXAMPLES / "arm.toml") == jl.Arm()


def test_example_leg_is_the_thesis_leg():
    assert load_robot(EXAMPLES / "leg.toml") == thesis_leg()


def test_every_arm_key_maps_onto_the_field_of_its_name(tmp_path):
    extra = 'load_mass = 0.5\njoint_friction = 0.01\ngravity = 9.8\nload_model = "point_mass"\n'
    text = ARM + extra
    arm = load_robot(write(tmp_path, text.replace("link_mass = 1.0", "link_mass = 1.2")))
    assert arm == jl.Arm(1.2, 0.03, 0.15, 0.3, 0.01, 0.5, 9.8, "point_mass")
    assert isinstance(arm.link_mass, float)


def test_chain_keys_map_link_by_link(tmp_path):
    text = (
        '[chain]\ngravity = 9.0\nenergy_model = "appendix"\n'
        + LINK
        + "actuator_mass = 0.5\njoint_friction = 0.02\n"
        + LINK.replace("mass = 2.0", "mass = 1.0")
    )
    chain = load_robot(write(tmp_path, text))
    assert chain == PlanarChain(
        (2.0, 1.0),
        (0.1, 0.1),
        (0.2, 0.2),
        (0.4, 0.4),
        joint_masses=(0.5, 0.0),
        joint_friction=(0.02, 0.0),
        gravity=9.0,
        energy_model="appendix",
    )
    single = load_robot(write(tmp_path, LINK, "one.toml"))
    assert isinstance(single, PlanarChain) and single.n_joints == 1
    assert single.joint_masses is None and single.joint_friction is None


@pytest.mark.parametrize(
    ("text", "key", "message"),
    [
        (ARM + "colour = 1\n", "arm.colour", "unknown key"),
        (ARM + "[robot]\n", "robot", "unknown key"),
        (ARM.replace("length = 0.3", 'length = "0.3"'), "arm.length", "must be a number"),
        (ARM.replace("length = 0.3", "length = true"), "arm.length", "must be a number"),
        (ARM.replace("length = 0.3", "length = 0"), "arm.length", "must be > 0"),
        (ARM.replace("link_mass = 1.0", "link_mass = -1.0"), "arm.link_mass", "> 0"),
        (ARM + "load_mass = -0.1\n", "arm.load_mass", ">= 0"),
        (ARM + "gravity = nan\n", "arm.gravity", "finite"),
        (ARM + 'load_model = "mass"\n', "arm.load_model", "must be one of"),
        (ARM.replace("com_distance = 0.15", "com_distance = 150"), "arm.com_distance", "beyond"),
        (ARM.replace("link_inertia = 0.03", "link_inertia = 0.01"), "arm.link_inertia", "m d²"),
        (ARM.replace("length = 0.3\n", ""), "arm.length", "required key is missing"),
        (ARM + "[chain]\n", "chain", "belongs to"),
        ("arm = 3\n", "arm", "must be a table"),
        (LINK + "colour = 1\n", "link[1].colour", "unknown key"),
        (LINK + LINK.replace("com = 0.2", "com = -0.2"), "link[2].com", ">= 0"),
        (LINK.replace("length = 0.4", "length = 0.0"), "link[1].length", "> 0"),
        (LINK.replace("com = 0.2", "com = 0.5"), "link[1].com", "beyond"),
        (LINK.replace("inertia = 0.1", "inertia = 0.05"), "link[1].inertia", "m d²"),
        (LINK + "actuator_mass = -1\n", "link[1].actuator_mass", ">= 0"),
        (LINK.replace("mass = 2.0", "mass = [2.0]"), "link[1].mass", "must be a number"),
        ('[chain]\nenergy_model = "x"\n' + LINK, "chain.energy_model", "must be one of"),
        ("[chain]\ncolour = 1\n" + LINK, "chain.colour", "unknown key"),
        ("link = 3\n", "link", "one or more"),
    ],
)
def test_errors_name_file_and_key(tmp_path, text, key, message):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError, match=message) as error:
        load_robot(path)
    assert (error.value.path, error.value.key) == (str(path), key)
    assert str(error.value).startswith(f"{path}, key '{key}'")
    assert isinstance(error.value, ValueError)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "either an [arm] table or [[link]] tables"),
        (ARM + LINK, "either an [arm] table or [[link]] tables"),
        ("[arm\n", "not valid TOML"),
    ],
)
def test_file_level_errors(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError, match=re.escape(message)) as error:
        load_robot(path)
    assert error.value.path == str(path) and error.value.key is None


def test_encoding(tmp_path):
    bom = tmp_path / "bom.toml"
    bom.write_bytes("\ufeff# bras\n".encode() + ARM.encode())
    assert load_robot(bom) == jl.Arm()
    latin = tmp_path / "latin.toml"
    latin.write_bytes("# bras articulé\n".encode("latin-1") + ARM.encode())
    with pytest.raises(ConfigError, match="not UTF-8") as error:
        load_robot(latin)
    assert error.value.path == str(latin)
    with pytest.raises(ConfigError, match="cannot read"):
        load_robot(tmp_path / "missing.toml")
