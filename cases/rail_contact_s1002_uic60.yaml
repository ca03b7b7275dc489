# Wheel/rail contact geometry of the standard European pair: S1002 wheels (EN 13715, built in)
# on UIC60 / 60E1 rails (EN 13674-1, built in), standard gauge, at the two usual rail
# inclinations. Run with `mechsim rail-contact cases/rail_contact_s1002_uic60.yaml` or `mechsim run`.
name: rail_contact_s1002_uic60
description: >-
  S1002 on UIC60 at rail inclination 1:40 and 1:20, gauge 1435 mm, flange back spacing 1360 mm,
  nominal rolling radius 460 mm; rigid contact of a wheelset without yaw with its roll solved, lateral
  displacement from -10 to 10 mm; equivalent conicity by EN 15302 Annex B (Klingel wavelength of the
  nonlinear kinematic motion).
model:
  type: rail_contact
  wheel: S1002
  rail: UIC60
  inclination: 1/40
  gauge: 1435 mm
  flange_back_spacing: 1360 mm
  nominal_radius: 460 mm
analyses:
  contact_geometry:
    - name: inclination_1_40
      inclination: 1/40
    - name: inclination_1_20
      inclination: 1/20
