"""
The one exception type that the core raises for bad input.

Every entry point of :mod:`rot_convert.core` raises :class:`RotationError` (a
:class:`ValueError` subclass) for input that is not a valid rotation or not a valid
convention name. Its message names the problem, what was expected and the value that was
received; its :attr:`RotationError.reason` is a short machine-readable code from
:data:`REASONS`, which the node uses to count rejected messages by reason.
"""

#: The reason of bytes that are no serialized message of the input type (see REASONS).
MALFORMED = 'malformed'

REASONS = (
    'shape',            # wrong length or shape
    'non_finite',       # NaN or +-Inf anywhere
    'zero_norm',        # quaternion of (near) zero norm
    'norm_error',       # quaternion too far from unit norm to be trusted
    'determinant',      # matrix with det <= 0 (a reflection or singular)
    'orthonormality',   # matrix too far from orthonormal to be projected
    'sequence',         # unknown Euler sequence
    'option',           # unknown option value (sign policy, unit, ...)
    'covariance',       # a covariance that is no covariance (REP 145 flag, not PSD, ...)
    MALFORMED,          # bytes that are no serialized message of the input type
)


class RotationError(ValueError):
    """
    Raise for input that is not a valid rotation, with a reason code.

    :param message: what is wrong, what was expected and what was received.
    :param reason: one of :data:`REASONS`.
    """

    def __init__(self, message: str, reason: str) -> None:
        super().__init__(message)
        self.reason = reason
