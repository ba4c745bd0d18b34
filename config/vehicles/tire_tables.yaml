# Load-carrying capacity of the tires of the bundled vehicles: the load per tire by inflation
# pressure (rows) and speed (columns), as an agricultural tire data book prints it. A vehicle
# file names this file with `tire_tables:`; a wheel whose `tire` (size and service
# description) is listed here gets its table, others get load advice only.
#
# NOT a manufacturer's table. Seed 000 names the sizes (rear 480/80R46, front 420/90R30) but
# no make, service description or data book. The service descriptions and every number below
# are ASSUMED, written from the documented fit that data books for radial tractor drive-wheel
# tires follow (ETRTO Standards Manual, agricultural tyres):
#   1. service description: 158A8 (rear) and 147A8 (front), usual for these sizes. The load
#      index gives the load carried at the reference pressure at the speed of the speed
#      symbol (ISO 4000-1 / ETRTO load-index table: 158 = 4250 kg, 147 = 3075 kg; A8 =
#      40 km/h); the reference pressure of standard (not IF or VF) radial tractor tires is
#      1.6 bar, and the load index is their largest load at 40 km/h (no row above 1.6 bar);
#   2. pressure: capacity proportional to p^0.585 (the Tire and Rim Association load formula,
#      the exponent of physics/tires.py TRA_PRESSURE_EXPONENT), down to 0.8 bar, the lowest
#      pressure such tables list for standard tires (IF and VF tires go lower);
#   3. speed: +50 % at 10 km/h, +23 % at 20 km/h, +7 % at 30 km/h over the load index, the
#      load variation with speed that data books print for tractor drive wheels of speed
#      symbol A8 in field work; no higher load below 10 km/h, none allowed above 40 km/h.
# Loads are the fit rounded to 5 kg (test/physics/test_tire_tables.py holds them to it).
# Replace an entry by the tire's own data-book table when it is known: any table whose loads
# rise with pressure and do not rise with speed is taken.
tires:
  - tire: "480/80R46 158A8"
    source: "assumed: ETRTO-style fit (load index 158 at 1.6 bar and 40 km/h, load ~ p^0.585, speed factors 1.50/1.23/1.07/1.00), not a data book"
    inflation: ["0.8 bar", "1.0 bar", "1.2 bar", "1.4 bar", "1.6 bar"]
    speed: ["10 km/h", "20 km/h", "30 km/h", "40 km/h"]
    load:
      - ["4250 kg", "3485 kg", "3030 kg", "2835 kg"]
      - ["4845 kg", "3970 kg", "3455 kg", "3230 kg"]
      - ["5390 kg", "4420 kg", "3845 kg", "3590 kg"]
      - ["5895 kg", "4835 kg", "4205 kg", "3930 kg"]
      - ["6375 kg", "5230 kg", "4550 kg", "4250 kg"]
  - tire: "420/90R30 147A8"
    source: "assumed: ETRTO-style fit (load index 147 at 1.6 bar and 40 km/h, load ~ p^0.585, speed factors 1.50/1.23/1.07/1.00), not a data book"
    inflation: ["0.8 bar", "1.0 bar", "1.2 bar", "1.4 bar", "1.6 bar"]
    speed: ["10 km/h", "20 km/h", "30 km/h", "40 km/h"]
    load:
      - ["3075 kg", "2520 kg", "2195 kg", "2050 kg"]
      - ["3505 kg", "2875 kg", "2500 kg", "2335 kg"]
      - ["3900 kg", "3195 kg", "2780 kg", "2600 kg"]
      - ["4265 kg", "3500 kg", "3045 kg", "2845 kg"]
      - ["4610 kg", "3780 kg", "3290 kg", "3075 kg"]
