# The shipped material library of hda.  Every entry names its source; a config
# adds or replaces entries under its own `materials:` key (same format, source
# optional).  Elastic entries: youngs_modulus, density, loss_factor, poisson.
# Viscoelastic (shear) entries: model constant | master-curve | fractional-zener,
# and optionally thickness: the layer thicknesses the product comes in (design).
hda: 1
materials:

  # ---- Base beams and constraining layers (elastic) ----------------------

  Al-6082:
    youngs_modulus: 70 GPa
    density: 2700 kg/m^3
    loss_factor: 1e-4
    poisson: 0.33
    source: >-
      Aluminium, Bies & Hansen, Engineering Noise Control, Table C.1 (THEORY.md 9;
      paper 3.1: E 70 GPa, rho 2700). Loss factor 1e-4 is the material value, the low
      end of the 1e-4..0.01 range there; an assembled beam may reach 0.01: override
      under materials: with a measured value.

  Al-6061:
    youngs_modulus: 68.9 GPa
    density: 2700 kg/m^3
    loss_factor: 1e-4
    poisson: 0.33
    source: >-
      Aluminium 6061-T6, ASM Aerospace Specification Metals data sheet (E 68.9 GPa,
      rho 2.70 g/cm^3, nu 0.33). Loss factor 1e-4 as for Al-6082 (Bies & Hansen,
      Table C.1, material value).

  steel:
    youngs_modulus: 207 GPa
    density: 7850 kg/m^3
    loss_factor: 1e-4
    poisson: 0.29
    source: >-
      Mild steel, Bies & Hansen, Engineering Noise Control, Table C.1 (THEORY.md 9:
      207-210 GPa, 7850 kg/m^3). Loss factor 1e-4, the material value (as built up
      to 0.01).

  3M-2552-foil:
    youngs_modulus: 70 GPa
    density: 2700 kg/m^3
    loss_factor: 1e-4
    poisson: 0.33
    source: >-
      The 0.254 mm aluminium constraining layer of 3M damping foil 2552 (THEORY.md 9).
      The alloy is not stated, so aluminium values of Bies & Hansen Table C.1. Pair it
      with 3M-2552-core at 0.127 mm.

  # ---- Viscoelastic cores --------------------------------------------------

  ISD112-master:
    model: master-curve
    density: 1000 kg/m^3
    frequency: [1e0 Hz, 1e1 Hz, 1e2 Hz, 1e3 Hz, 1e4 Hz, 1e5 Hz, 1e6 Hz, 1e7 Hz, 1e8 Hz,
                1e9 Hz, 1e10 Hz, 1e11 Hz, 1e12 Hz]
    storage_modulus: [1.72688e4 Pa, 2.33865e4 Pa, 3.49390e4 Pa, 5.76323e4 Pa,
                      1.03151e5 Pa, 2.10295e5 Pa, 6.59947e5 Pa, 2.06023e6 Pa,
                      5.83327e6 Pa, 1.48629e7 Pa, 3.25633e7 Pa, 6.16925e7 Pa,
                      1.01069e8 Pa]
    loss_modulus: [3.51806e3 Pa, 5.35067e3 Pa, 8.25596e3 Pa, 1.67974e4 Pa,
                   5.72383e4 Pa, 1.79910e5 Pa, 6.57567e5 Pa, 1.95406e6 Pa,
                   3.57017e6 Pa, 5.60247e6 Pa, 7.33290e6 Pa, 5.40189e6 Pa,
                   2.48077e6 Pa]
    shift:
      temperature: [-10 degC, 0 degC, 10 degC, 20 degC, 30 degC, 40 degC, 50 degC,
                    60 degC, 70 degC, 80 degC, 90 degC, 100 degC, 110 degC, 120 degC]
      a_T: [1.32885e7, 9.16273e5, 1.14678e5, 2.45660e4, 9.00720e3, 2.99114e3,
            1.27940e3, 7.10070e2, 2.88513e2, 1.96644e2, 1.37261e2, 1.03674e2,
            6.84906e1, 4.66815e1]
    source: >-
      3M ISD112 (1993) master curve and shift table, SDTools "Representing
      viscoelastic materials", verbatim (THEORY.md 9); at 20 degC and 100 Hz
      G' = 1.03 MPa, eta = 0.98. Density ~1000 kg/m^3 assumed for an acrylic polymer
      (no value in the sources).

  ISD112-zener:
    model: fractional-zener
    density: 1000 kg/m^3
    g0: 3.504e5 Pa
    g_inf: 3.062e9 Pa
    alpha: 0.675
    tau: 8.230e-9 s
    source: >-
      Fractional Zener fit of ISD112, Van Beeumen, Meerbergen & Michiels, SIAM J. Sci.
      Comput. 35(1), 2013 (THEORY.md 9). One temperature only: the model ignores T.
      At 100 Hz G' = 0.75 MPa, eta = 0.96. Density ~1000 kg/m^3 assumed (acrylic).

  ISD113:
    model: constant
    thickness: [0.508 mm]
    shear_modulus: 0.8 MPa
    loss_factor: 1.1
    density: 1000 kg/m^3
    source: >-
      G from the paper's Table 2 (20 degC, 100-150 Hz; 0.508 mm layers). Loss factor
      1.1 is the peak value of Ver & Beranek, Noise and Vibration Control Engineering,
      Table 14.1; its peak lies at -28.9 degC for 100 Hz, so at 20 degC this is an
      upper bound. Density ~1000 kg/m^3 assumed (acrylic).

  ISD112:
    model: constant
    thickness: [0.254 mm]
    shear_modulus: 3 MPa
    loss_factor: 0.98
    density: 1000 kg/m^3
    source: >-
      G from the paper's Table 2 (20 degC, 100-150 Hz; 0.254 mm layers). Loss factor
      0.98 from the SDTools ISD112 master curve at 20 degC and 100 Hz (see
      ISD112-master; Ver & Beranek Table 14.1 give a peak of 1.2 at 4.4 degC).
      Density ~1000 kg/m^3 assumed (acrylic).

  C-1002-01:
    model: constant
    thickness: [0.381 mm]
    shear_modulus: 20 MPa
    loss_factor: 1.9
    density: 1000 kg/m^3
    source: >-
      G from the paper's Table 2 (20 degC, 100-150 Hz; 0.381 mm layers). Loss factor
      1.9 is the C-1002 peak value of Ver & Beranek, Noise and Vibration Control
      Engineering, Table 14.1, whose peak lies at 12.8 degC for 100 Hz, near the 20
      degC of use (an upper bound). Density ~1000 kg/m^3 assumed (acrylic).

  C-1002-03:
    model: constant
    thickness: [0.762 mm]
    shear_modulus: 20 MPa
    loss_factor: 1.9
    density: 1000 kg/m^3
    source: >-
      The same C-1002 polymer as C-1002-01 in 0.762 mm layers (paper Table 2: 20 MPa
      at 20 degC, 100-150 Hz). Loss factor 1.9: Ver & Beranek Table 14.1 peak value,
      an upper bound. Density ~1000 kg/m^3 assumed (acrylic).

  3M-2552-core:
    model: constant
    shear_modulus: 171.9 kPa
    loss_factor: 7.57
    density: 1130 kg/m^3
    source: >-
      3M damping foil 2552's 0.127 mm core; density from its 0.83 kg/m^2 with the
      0.254 mm aluminium (THEORY.md 9). G and eta identified by hda identify
      (examples/identify/paper-2020-foil.yaml, constant fit) from the paper's Table 7
      passive loss factors 0.073 and 0.069 on the Table 9 full foil, x/L 0.06-0.92.
      eta 7.57 fits hda's model of that beam, not a real polymer (docs/identify.md);
      it replaces the assumed G 1 MPa, eta 1.0.
