# Seed 000 Table 1: black-soil sandy loam of the field test (Jianshan Farm, Beidahuang).
# Bekker/Mohr-Coulomb parameters and the concentration factor are the paper's. The paper gives
# no soil strength: the precompression-stress profile below is ASSUMED (a loosened sandy-loam
# tillage layer over a firmer plough pan, moist conditions) so that risk can be computed;
# replace it with measured values or a pedotransfer block:
#   precompression: {depths: ["0 m", "0.5 m"], pedotransfer: severiano_2013}
# together with clay_fraction, matric_suction (and bulk_density for schjonning_lamande_2018).
name: black_soil_sandy_loam
kc: "24.9 kN/m^(n+1)"
kphi: "3573 kN/m^(n+2)"
n: 1.09
cohesion: "2.5 kPa"
friction_angle: "28.2 deg"
shear_modulus_k: "0.041 m"
concentration_factor: 2      # Table 1 (v = 2; Sohne's classes would put a moist soil at 5)
# The soil memory of the field map (physics/soil_memory.py): ASSUMED as well, the paper gives
# neither. Dry bulk density of the undisturbed soil, and the compression index lambda of its
# virgin compression line (specific volume per unit ln stress; sandy loams about 0.1-0.15).
bulk_density: "1300 kg/m3"
compression_index: 0.12
precompression:
  depths: ["0 m", "0.25 m", "0.35 m", "1.0 m"]
  pc: ["60 kPa", "60 kPa", "120 kPa", "100 kPa"]
