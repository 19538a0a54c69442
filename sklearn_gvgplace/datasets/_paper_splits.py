"""The paper's training maps of each real dataset, picked from the map names."""

__all__ = ["paper_train_maps"]


def paper_train_maps(names, dataset):
    """The training-map sets of the paper's experiment on a real dataset.

    Liao et al. (2016) train on one building and test on the others:

    - ``"cold"``: two runs, trained on every Freiburg sequence (names that
      start with ``"Freiburg"``), then on every Saarbruecken one (names that
      start with ``"Saar"``, whatever the spelling of the umlaut);
    - ``"ipa"``: one run, trained on the Intel lab map (names that contain
      ``"intel"``, in any case).

    Parameters
    ----------
    names : iterable of str
        Names of the loaded maps, e.g. of
        :func:`load_cold_sequences` or :func:`load_labeled_grid`.
    dataset : {"cold", "ipa"}
        The dataset the maps come from.

    Returns
    -------
    train_maps : list of list of str
        One list of map names per run, in the order of ``names``: the
        ``train_maps`` of :func:`~sklearn_gvgplace.experiments.run_paper_protocol`.

    Raises
    ------
    ValueError
        For an unknown dataset, or when the paper's training maps are not among
        ``names``.

    Examples
    --------
    >>> from sklearn_gvgplace.datasets import paper_train_maps
    >>> names = ["Freiburg/seq1", "Freiburg/seq2", "Saarbrucken/seq1"]
    >>> paper_train_maps(names, "cold")
    [['Freiburg/seq1', 'Freiburg/seq2'], ['Saarbrucken/seq1']]
    >>> paper_train_maps(["training_Fr52", "training_intel"], "ipa")
    [['training_intel']]
    """
    names = list(names)
    if dataset == "cold":
        freiburg = [n for n in names if n.startswith("Freiburg")]
        saarbruecken = [n for n in names if n.startswith("Saar")]
        missing = [
            building
            for building, found in (("Freiburg", freiburg), ("Saar", saarbruecken))
            if not found
        ]
        if missing:
            raise ValueError(
                "paper_train_maps: the COLD runs train on the Freiburg and on the "
                "Saarbruecken sequences; no map name starts with "
                + " or ".join(repr(b) for b in missing)
                + f" among {names}."
            )
        return [freiburg, saarbruecken]
    if dataset == "ipa":
        intel = [n for n in names if "intel" in n.lower()]
        if not intel:
            raise ValueError(
                "paper_train_maps: the ipa run trains on the Intel lab map (a name "
                f"containing 'intel'); it is not among the maps {names}."
            )
        return [intel]
    raise ValueError(
        f"paper_train_maps: dataset must be 'cold' or 'ipa', got {dataset!r}."
    )
