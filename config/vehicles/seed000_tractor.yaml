# Seed 000 (heavy tractor + deep-loosening implement), Table 1 and section 4.1.
# From the paper: tractor 7770 kg, implement 1000 kg, 205 hp, rear 480/80R46 at 1.8 bar,
# front 420/90R30. Table 1 prints 762 mm as the front "tire outer diameter": that is the
# 30-inch rim (30 x 25.4 mm); the outer diameter of a 420/90R30 is 0.762 + 2*0.42*0.9 = 1.518 m.
# Everything else below is NOT in the paper: plausible values for a 205 hp row-crop tractor
# (wheelbase, track widths, CoG, hitch and implement geometry), marked "assumed", and the tires'
# service descriptions 158A8 and 147A8 with their load tables (assumed, see tire_tables.yaml).
#
# Reference frame of this file: x forward from the rear axle, y left from the centreline,
# heights above ground. The loader moves everything to the body frame (origin below the CoG).
name: seed000_tractor
tire_tables: tire_tables.yaml   # load-carrying capacity by inflation and speed (assumed)
mass: "7770 kg"
cog:
  x: "1.10 m"        # assumed: 61 % of the tractor's weight on the rear axle (wheelbase 2.85 m)
  height: "1.00 m"   # assumed
hitch:               # lower-link hitch point, on the line of action of the draught (assumed)
  x: "-1.00 m"
  height: "0.55 m"
implement:           # deep-tooth loosener, fully mounted on the three-point linkage
  mass: "1000 kg"
  x: "-1.60 m"       # assumed implement CoG 1.6 m behind the rear axle
  height: "0.70 m"   # assumed
  carried_fraction: 1.0
gears:
  - name: rear_left
    type: wheel
    x: "0 m"
    y: "0.95 m"      # assumed rear track width 1.90 m
    tire: "480/80R46 158A8"
    inflation: "1.8 bar"
    recommended_inflation: "1.8 bar"   # assumed: paper gives none; the operator's setting
  - name: rear_right
    type: wheel
    x: "0 m"
    y: "-0.95 m"
    tire: "480/80R46 158A8"
    inflation: "1.8 bar"
    recommended_inflation: "1.8 bar"
  - name: front_left
    type: wheel
    x: "2.85 m"      # assumed wheelbase
    y: "0.95 m"      # assumed front track width 1.90 m
    tire: "420/90R30 147A8"
    inflation: "1.6 bar"               # assumed: the paper gives only the rear pressure
    recommended_inflation: "1.6 bar"
    pendulum_axle: true                # tractor front axles pivot: no roll moment
  - name: front_right
    type: wheel
    x: "2.85 m"
    y: "-0.95 m"
    tire: "420/90R30 147A8"
    inflation: "1.6 bar"
    recommended_inflation: "1.6 bar"
    pendulum_axle: true
