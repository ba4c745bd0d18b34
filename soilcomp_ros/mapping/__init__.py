"""The georeferenced compaction map of a field, without ROS.

``projection`` (WGS 84 fixes to metres in a UTM zone), ``footprint`` (the cells each running
gear's contact patch covers and the stress under them), ``field_map`` (the tiled map: per cell
and depth the largest sigma_z / Pc, the passes, the last pass, the soil state; saved and
loaded), ``outputs`` (GeoJSON, GeoTIFF, OccupancyGrid data, statistics, summary lines and the
picture).
"""
