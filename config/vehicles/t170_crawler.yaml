# Seed 001: chain-track tractor T-170M1.03-55 (ChTZ-UralTRAK), semi-rigid suspension.
# From the paper: support surface length L = 2.88 m (a = 1.44 m), track width b = 0.51 m,
# six support rollers (1st = front, 6th = rear), hitch height 0.4 m (0.35 m recommended),
# hook forces 40-80 kN, CoG 0.165 m forward of the support-surface middle (eq. 4 at 80 kN).
# NOT in the paper (assumed): operating mass 14 t (gives p_av = Ge / (2 b L) = 47 kPa, inside
# the paper's 45-60 kPa band for agricultural crawlers), CoG height, track gauge, roller
# spacing (even over the support length), hitch x, frame height.
#
# Reference frame of this file: x forward from the middle of the support surface.
name: t170_crawler
mass: "14000 kg"
cog:
  x: "0.165 m"
  height: "1.00 m"   # assumed
hitch:
  x: "-1.90 m"       # assumed: 0.46 m behind the rear end of the support surface
  height: "0.40 m"
gears:
  - name: left_track
    type: track
    x: "0 m"
    y: "0.94 m"      # assumed track gauge 1.88 m
    length: "2.88 m"
    width: "0.51 m"
    rollers: ["1.30 m", "0.78 m", "0.26 m", "-0.26 m", "-0.78 m", "-1.30 m"]
    support: flat    # as built; "elliptic" is the paper's modified bypass (rollers lowered)
    frame_height: "0.45 m"
  - name: right_track
    type: track
    x: "0 m"
    y: "-0.94 m"
    length: "2.88 m"
    width: "0.51 m"
    rollers: ["1.30 m", "0.78 m", "0.26 m", "-0.26 m", "-0.78 m", "-1.30 m"]
    support: flat
    frame_height: "0.45 m"
