"""Bad input from Python: a bad plugin configuration fails mujoco's own model loading with a
ValueError naming the instance, the key and the value; a bad controller element raises
biomorph.ConfigError (a ValueError) naming the field and the value (the object keyword's too);
wrong argument types raise TypeError naming what was expected."""

import mujoco
import pytest

import biomorph
from conftest import MODEL_DIR


def write_variant(tmp_path, source, old, new):
    text = source.read_text()
    assert old in text
    path = tmp_path / source.name
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("loader", [biomorph.load_model, lambda p: mujoco.MjModel.from_xml_path(str(p))],
                         ids=["biomorph.load_model", "mujoco.MjModel.from_xml_path"])
def test_a_bad_plugin_value_fails_loading_naming_instance_key_and_value(tmp_path, loader):
    path = write_variant(tmp_path, MODEL_DIR / "rolling_hinge.xml", 'value="1e4,5"', 'value="-1e4,5"')
    with pytest.raises(ValueError) as error:
        loader(path)
    message = str(error.value)
    for part in ("mcp", "stiffness", "-1e4,5"):
        assert part in message


def test_load_model_puts_the_error_on_one_line(tmp_path):
    path = write_variant(tmp_path, MODEL_DIR / "rolling_hinge.xml", '<config key="type" value="hinge"/>',
                         '<config key="type" value="hinges"/>')
    with pytest.raises(ValueError) as error:
        biomorph.load_model(path)
    assert "\n" not in str(error.value) and "hinges" in str(error.value)


def test_a_bad_controller_value_raises_config_error_naming_field_and_value(tmp_path, hand_path):
    path = write_variant(tmp_path, hand_path, "kappa=0.5", "kappa=-2")
    model = biomorph.load_model(path)
    with pytest.raises(biomorph.ConfigError) as error:
        biomorph.HandController(model, model_path=str(path))
    assert isinstance(error.value, ValueError)
    for part in (str(path), "biomorph:controller", "kappa", "-2"):
        assert part in str(error.value)


def test_a_model_without_a_controller_element_says_so():
    model = biomorph.load_model(MODEL_DIR / "rolling_hinge.xml")
    assert not biomorph.has_controller(model)
    with pytest.raises(ValueError, match="biomorph:controller"):
        biomorph.HandController(model)


def test_wrong_argument_types_name_the_expected_type():
    model = biomorph.load_model(MODEL_DIR / "rolling_hinge.xml")
    with pytest.raises(TypeError, match="mujoco.MjModel"):
        biomorph.Plant("models/rolling_hinge.xml")
    with pytest.raises(TypeError, match="mujoco.MjData"):
        biomorph.Plant(model).contact_forces(model)
    with pytest.raises(KeyError, match="nope"):
        biomorph.Plant(model).contact_index("nope")


def test_a_bad_delay_is_refused(hand_path):
    model = biomorph.load_model(hand_path)
    with pytest.raises(ValueError, match="'later'"):
        biomorph.HandController(model, delay="later")


def test_an_object_given_from_python_that_is_no_body_is_named(hand_path):
    model = biomorph.load_model(hand_path)
    with pytest.raises(biomorph.ConfigError) as error:
        biomorph.HandController(model, model_path=str(hand_path), object="no_such_body")
    message = str(error.value)
    for part in (str(hand_path), "biomorph:controller", 'object: "no_such_body" is not a body of the model'):
        assert part in message, message
