# Seed 004 Table 4: North Gower clayey loam; x_lim = 5 mm (section 4). No strength data.
name: north_gower_loam
kc: "41.6 kN/m^(n+1)"
kphi: "2471 kN/m^(n+2)"
n: 0.73
cohesion: "6.1 kPa"
friction_angle: "26.6 deg"
shear_limit: "5 mm"
