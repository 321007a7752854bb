# The shipped transducer library of hda.  The core checks only that each entry
# is a mapping with a source; the piezo plugin reads and validates the rest.
# Keys: length, width, thickness (overall); ceramic {length, width, thickness,
# d31, s11, density, k31, g31}; cover {thickness, youngs_modulus, density} for
# each of the two polymer layers around the ceramic (absent for a bare plate);
# loss_factor (structural, optional) in ceramic and cover;
# capacitance; v_max (off the shelf) and v_max_optimised (with a stronger
# amplifier, where known).
hda: 1
transducers:

  P-876.A12:
    length: 61 mm
    width: 35 mm
    thickness: 0.5 mm
    ceramic:
      length: 50 mm
      width: 30 mm
      thickness: 0.2 mm
      d31: -180 pC/N
      s11: 16.1e-12 m^2/N
      density: 7800 kg/m^3
      k31: 0.35
      g31: -11.3e-3 V*m/N
      loss_factor: 0.0125
    cover:
      thickness: 0.15 mm
      youngs_modulus: 2.5 GPa
      density: 1420 kg/m^3
      loss_factor: 0.02
    capacitance: 90 nF
    v_max: 100 V
    v_max_optimised: 250 V
    source: >-
      PI DuraAct P-876.A12 with PIC255 ceramic, numbers of THEORY.md 8 (paper 3.2.1,
      3.3): 61 x 35 x 0.5 mm overall, ceramic 50 x 30 x 0.2 mm between two 0.15 mm
      polymer layers, 90 nF, d31 -180 pC/N, s11E 16.1e-12 m^2/N, 7800 kg/m^3, k31
      0.35, g31 -11.3e-3 V m/N, +-100 V off the shelf, +-250 V optimised. The polymer
      is not specified: Kapton-like polyimide assumed (E 2.5 GPa, 1420 kg/m^3).
      Loss factors: ceramic 1/Q_m = 1/80 (PI's PIC255 material data give Q_m = 80),
      polymer 0.02 (assumed, typical of polyimide films).  Without them the
      structure above the controlled mode is undamped, and an amplifier's lag
      destabilises it.

  PIC255-plate:
    length: 50 mm
    width: 30 mm
    thickness: 0.2 mm
    ceramic:
      length: 50 mm
      width: 30 mm
      thickness: 0.2 mm
      d31: -180 pC/N
      s11: 16.1e-12 m^2/N
      density: 7800 kg/m^3
      k31: 0.35
      g31: -11.3e-3 V*m/N
      loss_factor: 0.0125
    capacitance: 119 nF
    v_max: 100 V
    source: >-
      A bare PIC255 plate of the P-876.A12's ceramic size, PIC255 data of THEORY.md 8.
      Capacitance computed, eps33T = d31/g31 = 1.593e-8 F/m, C = eps33T * A / h =
      119 nF (the encapsulated P-876.A12 states 90 nF). v_max kept at the P-876's
      100 V (0.5 kV/mm) for like-for-like comparisons.

  PZT-5A-plate:
    length: 50 mm
    width: 30 mm
    thickness: 0.2 mm
    ceramic:
      length: 50 mm
      width: 30 mm
      thickness: 0.2 mm
      d31: -171 pC/N
      s11: 16.4e-12 m^2/N
      density: 7750 kg/m^3
      k31: 0.34
      g31: -11.4e-3 V*m/N
      loss_factor: 0.0133
    capacitance: 113 nF
    v_max: 100 V
    source: >-
      A generic PZT-5A (Navy type II) plate with typical catalogue values (e.g. Piezo
      Systems / APC PZT-5A data): d31 -171 pC/N, s11E 16.4e-12 m^2/N, 7750 kg/m^3,
      eps33T/eps0 1700, k31 0.34. g31 = d31/eps33T = -11.4e-3 V m/N and C = eps33T *
      A / h = 113 nF for 50 x 30 x 0.2 mm, computed. v_max 100 V (0.5 kV/mm) assumed.
      Loss factor 1/Q_m with the catalogue Q_m = 75.
