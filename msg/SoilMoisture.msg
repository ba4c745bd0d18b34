# Soil moisture at one instant, per probe depth: matric suction (a tensiometer) or volumetric
# water content (a TDR or capacitance probe), the other NaN. Where the soil description's
# precompression stress is a pedotransfer function of matric suction, a reading moves Pc and the
# verdict; water content is read as suction through the soil's water retention curve
# (van Genuchten 1980, config/soils). Published by the soil-moisture sensor's bridge.

# header.stamp: time of the reading; frame_id: the probe site.
std_msgs/Header header

# Depths of the probes (m, positive down, increasing).
float64[] depths

# Matric suction at each depth (Pa, positive: the soil holds the water); NaN where not measured.
float64[] matric_suction

# Volumetric water content at each depth (m^3/m^3); NaN where not measured.
float64[] water_content
