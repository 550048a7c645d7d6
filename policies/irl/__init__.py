"""Learning the hallway robot's sound choice from the demonstrator (the hallway study, seed 001, section 4).

dataset: a recorded `twin record hallway` dataset as the study's feature matrix and labels, checked.
labels: the sound classes, their grouping into 3 and the study's confidence-interval label adjustment.
folds: 5-fold cross-validation splits and random oversampling against the no_sound imbalance.
scores: accuracy and macro-averaged precision per fold (section 4.3).
linear: MaxEnt IRL with a linear reward fitted by L-BFGS-B (section 4.2.2).
ann: MaxEnt IRL with the study's ANN reward (section 4.2.3).
cloning: behaviour cloning of the sound choice, the baseline.
study: the cross-validated runs of all three, their per-epoch curves and figures.
"""
