"""Results turned into science: Persson-Brener theory (:mod:`.theory`), the alpha fits (:mod:`.fits`), the
friction from the dissipated power (:mod:`.dissipation`) and SI units at the edge (:mod:`.physical`)."""
