# The EN 15302 equivalent-conicity benchmark, case E1 (Annex E): the standard's rolling-radius
# difference table in, tan(gamma_e) vs amplitude out, checked against the standard's reference
# values and tolerance band (Annex F). No profiles: the contact geometry is the table.
name: rail_contact_en15302_e1
description: >-
  EN 15302 benchmark E1: the rolling-radius difference of Annex E (wheel A on rail A, both sides,
  level wheelset) as the standard tabulates it, y from -6.8 to 6.8 mm in steps of 0.1 mm; equivalent
  conicity by Annex B at the reference's amplitudes from 1.0 to 7.5 mm, compared with the reference
  tan(gamma_e) and its band +-min(0.05, 0.5 tan(gamma_e)). Data: cases/data/README.md.
model:
  type: rail_contact
  nominal_radius: 460 mm
contact:
  delta_r_table: data/rail/en15302_E1_delta_r.csv
  columns: {y: y_mm, delta_r: delta_r_mm}
  length_unit: mm
analyses:
  contact_geometry:
    name: E1
    amplitudes: [1 mm, 2 mm, 3 mm, 4 mm, 5 mm, 6 mm]
    reference:
      file: data/rail/en15302_ben_E1.dat
      columns: {amplitude: "0", tan_gamma_e: "1", upper: "2", lower: "3"}
