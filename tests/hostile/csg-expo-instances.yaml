camera: { position: [0, 2, -8], look_at: [0, 1, 0] }
define:
  l0: { sphere: { radius: 0.1 } }
  l1: { group: [ { instance: l0 }, { instance: l0, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l2: { union: [ { instance: l1 }, { instance: l1, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l3: { group: [ { instance: l2 }, { instance: l2, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l4: { union: [ { instance: l3 }, { instance: l3, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l5: { group: [ { instance: l4 }, { instance: l4, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l6: { union: [ { instance: l5 }, { instance: l5, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l7: { group: [ { instance: l6 }, { instance: l6, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l8: { union: [ { instance: l7 }, { instance: l7, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l9: { group: [ { instance: l8 }, { instance: l8, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l10: { union: [ { instance: l9 }, { instance: l9, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l11: { group: [ { instance: l10 }, { instance: l10, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l12: { union: [ { instance: l11 }, { instance: l11, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l13: { group: [ { instance: l12 }, { instance: l12, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l14: { union: [ { instance: l13 }, { instance: l13, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l15: { group: [ { instance: l14 }, { instance: l14, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l16: { union: [ { instance: l15 }, { instance: l15, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l17: { group: [ { instance: l16 }, { instance: l16, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l18: { union: [ { instance: l17 }, { instance: l17, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l19: { group: [ { instance: l18 }, { instance: l18, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l20: { union: [ { instance: l19 }, { instance: l19, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l21: { group: [ { instance: l20 }, { instance: l20, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l22: { union: [ { instance: l21 }, { instance: l21, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l23: { group: [ { instance: l22 }, { instance: l22, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l24: { union: [ { instance: l23 }, { instance: l23, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l25: { group: [ { instance: l24 }, { instance: l24, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l26: { union: [ { instance: l25 }, { instance: l25, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l27: { group: [ { instance: l26 }, { instance: l26, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l28: { union: [ { instance: l27 }, { instance: l27, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l29: { group: [ { instance: l28 }, { instance: l28, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l30: { union: [ { instance: l29 }, { instance: l29, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l31: { group: [ { instance: l30 }, { instance: l30, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l32: { union: [ { instance: l31 }, { instance: l31, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l33: { group: [ { instance: l32 }, { instance: l32, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l34: { union: [ { instance: l33 }, { instance: l33, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l35: { group: [ { instance: l34 }, { instance: l34, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l36: { union: [ { instance: l35 }, { instance: l35, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l37: { group: [ { instance: l36 }, { instance: l36, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l38: { union: [ { instance: l37 }, { instance: l37, transform: [{ translate: [0.01, 0, 0] }] } ] }
  l39: { group: [ { instance: l38 }, { instance: l38, transform: [{ translate: [0.01, 0, 0] }] } ] }
objects:
  - difference: [ { box: {} }, { instance: l39 } ]
