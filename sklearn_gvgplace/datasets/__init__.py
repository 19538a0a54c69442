"""Datasets: synthetic office buildings and loaders for real maps and laser logs."""

from ._carmen import CarmenLog, assign_nearest_scans, read_carmen_log
from ._cold import (
    COLD_CATEGORIES,
    COLD_PAPER_CLASSES,
    load_cold,
    load_cold_sequences,
    read_cold_room_outlines,
    read_cold_topo_nodes,
)
from ._labelled_grid import LABELLED_GRID_CODES, MOZOS_CLASS_NAMES, load_labelled_grid
from ._paper_splits import paper_train_maps
from ._ros import RosMap, read_ros_map, write_ros_map
from ._synthetic import (
    ALL_BUILDING_STYLES,
    ARTEFACT_KINDS,
    BUILDING_STYLES,
    make_buildings,
    make_office_building,
)

__all__ = [
    "ALL_BUILDING_STYLES",
    "ARTEFACT_KINDS",
    "BUILDING_STYLES",
    "COLD_CATEGORIES",
    "COLD_PAPER_CLASSES",
    "LABELLED_GRID_CODES",
    "MOZOS_CLASS_NAMES",
    "CarmenLog",
    "RosMap",
    "assign_nearest_scans",
    "load_cold",
    "load_cold_sequences",
    "load_labelled_grid",
    "make_buildings",
    "make_office_building",
    "paper_train_maps",
    "read_carmen_log",
    "read_cold_room_outlines",
    "read_cold_topo_nodes",
    "read_ros_map",
    "write_ros_map",
]
