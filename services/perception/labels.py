"""The detector's label space: ontology class names, and the primitive each class is measured as.

Labels are ontology classes in UpperCamelCase (the knowledge base makes ABox instances of them);
the shape tells the geometry which fit corrects the side the camera cannot see.
"""

from __future__ import annotations

from typing import Final, Literal

Shape = Literal["sphere", "cylinder", "extent"]

CLASSES: Final[tuple[str, ...]] = (
    "Apple",
    "Orange",
    "Banana",
    "Plate",
    "Box",
    "Cup",
    "Football",
    "WaterBottle",
    "Watermelon",
    "MilkBottle",
    "Drawer",
    "Cabinet",
)
"""Index i of the heatmap is CLASSES[i]; the committed weights' JSON repeats this list."""

SHAPES: Final[dict[str, Shape]] = {
    "Apple": "sphere",
    "Orange": "sphere",
    "Football": "sphere",
    "Watermelon": "sphere",
    "Cup": "cylinder",
    "WaterBottle": "cylinder",
    "MilkBottle": "cylinder",
    "Banana": "extent",
    "Plate": "extent",
    "Box": "extent",
    "Drawer": "extent",
    "Cabinet": "extent",
}
"""sphere: least-squares sphere; cylinder: upright circle fit plus top and support heights;
extent: oriented footprint rectangle of the visible points plus height above the support."""

SEE_THROUGH: Final[frozenset[str]] = frozenset({"WaterBottle"})
"""Classes whose depth is never their own (a clear plastic bottle: depth shows what stands
behind it, the table or the watermelon): they are measured by their outline standing on the
support seen around them, never by the points inside their box."""

OBJECT_CLASSES: Final[tuple[str, ...]] = tuple(
    c for c in CLASSES if c not in ("Plate", "Box", "Drawer", "Cabinet")
)
"""The graspable objects (the size and position targets are about these)."""


def shape_of(label: str) -> Shape:
    """The primitive a label is measured as; unknown labels (another model's) use extents."""
    return SHAPES.get(label, "extent")
