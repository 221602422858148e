"""The bilateral step over a master and a slave (the synergy port's two channels, issue 6)."""

__all__ = ["SESSION_HANDS"]

SESSION_HANDS = ("softhand",)
"""The slaves the seed 002 teleoperated benchmark (``teleop --scenario benchmark``, the
SoftHand's transport slide) runs on; ``balls`` and ``deviate`` take any slave."""
