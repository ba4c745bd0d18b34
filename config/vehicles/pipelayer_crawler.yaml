# Seed 002: pipe-laying crawler (agrothermics demonstrator, TU Dresden).
# From the paper: mass 25.3 t, CoG 2839 mm from the drive wheel (the rear tilting edge), two
# tracks, 12 rollers + drive wheel + idler = 14 load points per side, tool forces F_L,h and
# F_L,v transferred through the kinematics (line of the resulting tool force, Fig. 1).
# NOT in the paper (assumed): contact length 4.6 m with the 14 points evenly spaced, shoe
# width 0.70 m, gauge 2.40 m, CoG height 1.5 m, and the tool force's attachment point 1.5 m
# behind the drive wheel at 1.0 m depth (the centroid of the tool surface, working depth 2 m).
#
# Reference frame of this file: x forward from the drive wheel's contact point.
name: pipelayer_crawler
mass: "25300 kg"
cog:
  x: "2.839 m"
  height: "1.50 m"   # assumed
hitch:
  x: "-1.50 m"       # assumed, see above
  height: "-1.00 m"  # below ground: the tool force acts on the buried tool
gears:
  - &track
    name: left_track
    type: track
    x: "2.30 m"      # assumed: centre of a 4.6 m contact length
    y: "1.20 m"      # assumed gauge 2.40 m
    length: "4.60 m"
    width: "0.70 m"
    rollers: ["2.3000 m", "1.9462 m", "1.5923 m", "1.2385 m", "0.8846 m", "0.5308 m",
              "0.1769 m", "-0.1769 m", "-0.5308 m", "-0.8846 m", "-1.2385 m", "-1.5923 m",
              "-1.9462 m", "-2.3000 m"]   # idler (front), 12 rollers, drive wheel (rear)
    support: flat
    frame_height: "0.60 m"
  - <<: *track
    name: right_track
    y: "-1.20 m"
