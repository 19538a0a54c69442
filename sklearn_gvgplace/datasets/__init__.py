"""Datasets: synthetic office buildings and loaders for real maps and laser logs."""

from ..utils._deprecation import renamed_names_getattr
from ._carmen import CarmenLog, assign_nearest_scans, read_carmen_log
from ._cold import (
    COLD_CATEGORIES,
    COLD_PAPER_CLASSES,
    load_cold,
    load_cold_sequences,
    read_cold_room_outlines,
    read_cold_topo_nodes,
)
from ._labeled_grid import LABELED_GRID_CODES, MOZOS_CLASS_NAMES, load_labeled_grid
from ._paper_splits import paper_train_maps
from ._ros import RosMap, read_ros_map, write_ros_map
from ._synthetic._buildings import (
    ALL_BUILDING_STYLES,
    ARTEFACT_KINDS,
    BUILDING_STYLES,
    GENERATOR_VERSION,
    make_buildings,
    make_office_building,
)

__all__ = [
    "ALL_BUILDING_STYLES",
    "ARTEFACT_KINDS",
    "BUILDING_STYLES",
    "GENERATOR_VERSION",
    "COLD_CATEGORIES",
    "COLD_PAPER_CLASSES",
    "LABELED_GRID_CODES",
    "MOZOS_CLASS_NAMES",
    "CarmenLog",
    "RosMap",
    "assign_nearest_scans",
    "load_cold",
    "load_cold_sequences",
    "load_labeled_grid",
    "make_buildings",
    "make_office_building",
    "paper_train_maps",
    "read_carmen_log",
    "read_cold_room_outlines",
    "read_cold_topo_nodes",
    "read_ros_map",
    "write_ros_map",
]

# Renamed in 0.2.0 (one, American, spelling of the API); the old names
# still resolve, with a FutureWarning, until 0.4.0.
__getattr__ = renamed_names_getattr(
    __name__,
    {
        "LABELLED_GRID_CODES": "LABELED_GRID_CODES",
        "load_labelled_grid": "load_labeled_grid",
    },
    since="0.2.0",
    removed="0.4.0",
)
