# Fuzzy-WDO with the paper's published tuned parameters (Tables 4-5), untouched.
name: fwdo_paper
label: Fuzzy-WDO (published)
colour: darkred
