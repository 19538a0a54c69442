"""
=====================================================
The whole method: a pipeline under cross-validation
=====================================================

The paper's method is one scikit-learn :class:`~sklearn.pipeline.Pipeline`:
:class:`~sklearn_gvgplace.MultiLayerGVGTransformer` builds the layers, and
:class:`~sklearn_gvgplace.ConfidenceTreeFuser` trains one
:class:`~sklearn_gvgplace.GraphRegularizedSAEClassifier` per
layer and fuses their predictions. This example fits it on small synthetic
buildings with the paper's protocol: train on one building, the others take
part in training unlabelled, score the others. Scores ignore the unlabelled
rows (:func:`~sklearn_gvgplace.labeled_accuracy_score`).

The networks are trained for a few epochs only, to keep the example fast;
the accuracies are therefore well below what the full training reaches
(``gvgplace demo`` runs the full experiment).
"""

# %%
# Data: three small buildings
# ---------------------------
import time

import matplotlib.pyplot as plt
import numpy as np
from sklearn.metrics import accuracy_score
from sklearn.pipeline import Pipeline

from sklearn_gvgplace import (
    ConfidenceTreeFuser,
    GraphRegularizedSAEClassifier,
    LeaveManyOut,
    MultiLayerGVGTransformer,
    NodeTable,
    labeled_accuracy,
    labeled_accuracy_score,
    transductive_cross_validate,
)
from sklearn_gvgplace.datasets import make_buildings
from sklearn_gvgplace.plotting import plot_place_graph

buildings = make_buildings(n_buildings=3, scale=0.25, random_state=0)
X = NodeTable.from_graphs(buildings)
print(X)
for m, name in enumerate(X.map_names):
    labels = X.labels[X.map_ids == m]
    print(f"{name}: {labels.size} nodes, classes {np.unique(labels).tolist()}")

# %%
# The pipeline
# ------------
# Spelled out, with a network trained for very few epochs;
# ``make_gvg_pipeline(n_layers=3, ensemble=False, lambda_graph=1.0, pretrain_epochs=2,
# finetune_epochs=3, random_state=0, torch_num_threads=1)`` builds the same
# pipeline in one call.
pipe = Pipeline(
    [
        ("gvg", MultiLayerGVGTransformer(n_layers=3)),
        (
            "fuse",
            ConfidenceTreeFuser(
                GraphRegularizedSAEClassifier(
                    lambda_graph=1.0,
                    pretrain_epochs=2,
                    finetune_epochs=3,
                    random_state=0,
                    # A network this small trains fastest on one thread.
                    torch_num_threads=1,
                )
            ),
        ),
    ]
)

# %%
# The paper's protocol
# --------------------
# :func:`~sklearn_gvgplace.transductive_cross_validate` fits on *all* rows
# with the labels of the test rows hidden (-1), for every split of
# :class:`~sklearn_gvgplace.LeaveManyOut` (one training building per split;
# here buildings 0 and 1 in turn), and scores the test rows with
# :data:`~sklearn_gvgplace.labeled_accuracy`, which skips the rows whose true
# label is -1.
start = time.perf_counter()
res = transductive_cross_validate(
    pipe,
    X,
    X.labels,
    groups=X.map_ids,
    cv=LeaveManyOut(train_groups=[0, 1]),
    scoring=labeled_accuracy,
    return_estimator=True,
    return_indices=True,
)
print(f"{len(res['test_score'])} splits in {time.perf_counter() - start:.1f} s")
print("fused accuracy per split:", res["test_score"].round(3).tolist())

# %%
# Per test building and per layer
# -------------------------------
# The paper's tables: rows are test buildings, columns the layers on their
# own (each layer's prediction spread down to the layer-1 nodes) and the
# fusion. The fitted estimators of the splits saw every building.
for split, fitted in enumerate(res["estimator"]):
    layered = fitted.named_steps["gvg"].transform(X)
    fuser = fitted.named_steps["fuse"]
    columns = [fuser.predict_layer(layered, layer) for layer in range(3)]
    columns.append(fitted.predict(X))
    train_map = X.map_ids[res["indices"]["train"][split][0]]
    print(f"trained on {X.map_names[train_map]}:")
    print(f"  {'test map':22s}   L1     L2     L3     fusion")
    for m in np.unique(X.map_ids[res["indices"]["test"][split]]):
        rows = X.map_ids == m
        scores = [labeled_accuracy_score(X.labels[rows], c[rows]) for c in columns]
        print(f"  {X.map_names[m]:22s}" + "".join(f" {s:6.3f}" for s in scores))

# %%
# Why not plain accuracy
# ----------------------
# The estimator of the first split was fitted with ``y`` = the labels of
# building 0 and -1 for every row of the other buildings. Scored against that
# ``y``, plain accuracy counts every unlabelled row as an error (no prediction
# is -1); :func:`~sklearn_gvgplace.labeled_accuracy_score` scores the
# labelled rows only. Real maps hold unlabelled places in their true labels
# too (doorways), with the same effect.
fitted = res["estimator"][0]
y_pred = fitted.predict(X)
y_fit = np.where(X.map_ids == 0, X.labels, -1)
print(f"plain accuracy:    {accuracy_score(y_fit, y_pred):.3f}")
print(f"labelled accuracy: {labeled_accuracy_score(y_fit, y_pred):.3f}")

# %%
# The fused labels of a test building, errors marked:
rows = X.map_ids == 1
graph = X[rows].graphs[0]
errors = (graph.labels != -1) & (graph.labels != y_pred[rows])
fig, ax = plt.subplots(figsize=(8, 5))
plot_place_graph(
    graph,
    ax=ax,
    labels=y_pred[rows],
    errors=errors,
    node_size=8,
    title=f"{graph.name}: fused labels, errors marked",
)
fig.tight_layout()
