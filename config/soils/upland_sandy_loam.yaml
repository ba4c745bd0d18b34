# Seed 004 Table 4: Upland sandy loam; x_lim = 5 mm (section 4). No strength data.
name: upland_sandy_loam
kc: "65.5 kN/m^(n+1)"
kphi: "1418 kN/m^(n+2)"
n: 0.97
cohesion: "3.3 kPa"
friction_angle: "33.7 deg"
shear_limit: "5 mm"
