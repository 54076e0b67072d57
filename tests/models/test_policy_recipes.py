"""The shipped policy recipes load and ask for features that lfd's rollouts write, in their shapes."""

from __future__ import annotations

from pathlib import Path

import pytest

from lfd.config import load_yaml
from lfd.envs import spec as S
from lfd.models.policy_train import PolicyRecipe
from lfd.policies.scene_state import POUR_SCENE_NAMES

RECIPES = sorted((Path(__file__).parents[2] / "train").glob("policy_*.yaml"))
SHAPES = {"observation.state": [len(S.STATE_NAMES)], "observation.environment_state": [len(POUR_SCENE_NAMES)],
          "observation.images.front": [3, 96, 128]}     # the image recipe's rollouts: --image-size 128x96


@pytest.mark.parametrize("path", RECIPES, ids=lambda p: p.name)
def test_a_recipe_asks_for_what_the_rollouts_give(path):
    recipe = load_yaml(PolicyRecipe, path)
    assert recipe.budget_cpu_min and recipe.steps * recipe.batch_size > 0
    wanted = recipe.lerobot.get("policy.input_features", {})
    for name, feature in wanted.items():
        assert name in SHAPES and feature["shape"] == SHAPES[name], (name, feature)


def test_the_recipes_are_found():
    assert {p.name for p in RECIPES} >= {"policy_pour_state_act.yaml", "policy_pour_joints_act.yaml",
                                         "policy_pour_image_act.yaml"}
