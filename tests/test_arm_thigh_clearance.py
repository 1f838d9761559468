"""tools/arm_thigh_clearance.py: the forearm-thigh gap with arm angles put back."""
import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))


@pytest.fixture(scope="module")
def pose():
    from search_ac_arm_pose import Pose
    return Pose()


def test_seated_ac_pose_clears_the_thighs_and_putting_arms_back_restores_it(pose):
    from arm_thigh_clearance import HOLDS, forearm_thigh_gap
    seated = {c: [v] for c, v in pose.q.items()}
    gap = forearm_thigh_gap(pose, seated.__getitem__, 0)
    assert gap >= 10.0     # the pose search asks >= 10 mm from both thighs, seated
    # humeri rotated out 20 deg lower the forearms towards the thighs ...
    drifted = dict(seated, **{f"arm_rot_{s}": [pose.q[f"arm_rot_{s}"] - math.radians(20)]
                              for s in "rl"})
    low = forearm_thigh_gap(pose, drifted.__getitem__, 0)
    assert low < gap - 20.0
    # ... and putting the rotation (or every arm angle) back gives the seated gap again,
    # while putting back an angle that did not move changes nothing
    for hold in ("arm_rot", "all arm"):
        assert forearm_thigh_gap(pose, drifted.__getitem__, 0, HOLDS[hold]) == pytest.approx(gap)
    assert forearm_thigh_gap(pose, drifted.__getitem__, 0, HOLDS["elbow_flex"]) == pytest.approx(low)
