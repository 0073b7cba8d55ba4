"""Exceptions shared by the whole package."""


class DegenerateGeometryError(ValueError):
    """The geometry of the input does not determine the answer.

    Raised, with the cause in the message, for coplanar or too few calibration points,
    rays parallel to the known plane, points behind the camera, parallel rays in
    triangulation and similar cases. It is a ``ValueError`` so that callers that only
    guard against bad input still catch it.
    """
