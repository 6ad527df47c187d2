"""A small multilayer perceptron in numpy with online back-propagation and Adam.

Layers are dense: ``y = act(x @ W + b)``. Hidden activation ``"sigmoid"`` or ``"tanh"``, output
activation ``"sigmoid"`` or ``"linear"``. ``sizes = (n_in, n_out)`` gives a single-layer
perceptron. Inputs are rows: ``x`` has shape ``(N, n_in)`` (a 1-D vector is one row).

The loss is ``½ Σ_i w_i ‖y_i − t_i‖² / Σ_i w_i`` (weighted mean over the batch); with one sample
and ``w = 1`` it is the classic ``½‖y − t‖²`` of online back-propagation.

All parameters live in one vector (:attr:`MLP.flat`; ``weights[k]`` and ``biases[k]`` are views
of it, layer by layer, each weight matrix row-major then its bias), so :class:`Adam` updates
the whole network in a handful of array operations instead of a handful per parameter array.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["MLP", "Adam"]

_HIDDEN = ("sigmoid", "tanh")
_OUTPUT = ("sigmoid", "linear")


def _sigmoid(z: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * z))


class MLP:
    """Dense network with biases. Parameters live in ``weights[k]`` (n_k, n_k+1), ``biases[k]``."""

    def __init__(
        self,
        sizes: Sequence[int],
        hidden: str = "sigmoid",
        output: str = "sigmoid",
        rng: np.random.Generator | None = None,
    ) -> None:
        if len(sizes) < 2:
            raise ValueError("an MLP needs at least an input and an output size")
        if hidden not in _HIDDEN or output not in _OUTPUT:
            raise ValueError(f"hidden must be one of {_HIDDEN}, output one of {_OUTPUT}")
        self.sizes = tuple(int(s) for s in sizes)
        self.hidden = hidden
        self.output = output
        rng = rng if rng is not None else np.random.default_rng(0)
        pairs = list(zip(self.sizes[:-1], self.sizes[1:], strict=True))
        self.flat = np.zeros(sum(n_in * n_out + n_out for n_in, n_out in pairs))
        """Every parameter, layer by layer: W0 (row-major), b0, W1, b1, ..."""
        self.weights: list[np.ndarray] = []
        self.biases: list[np.ndarray] = []
        self.move_to(self.flat)
        for weight, (n_in, n_out) in zip(self.weights, pairs, strict=True):
            limit = np.sqrt(6.0 / (n_in + n_out))  # Glorot uniform
            weight[...] = rng.uniform(-limit, limit, (n_in, n_out))

    def views(self, vector: np.ndarray) -> dict[str, np.ndarray]:
        """``vector`` (laid out as :attr:`flat`) cut into views shaped like the parameters:
        ``{"W0": (n_0, n_1), "b0": (n_1,), "W1": ...}``."""
        out: dict[str, np.ndarray] = {}
        start = 0
        for k, (n_in, n_out) in enumerate(zip(self.sizes[:-1], self.sizes[1:], strict=True)):
            out[f"W{k}"] = vector[start : start + n_in * n_out].reshape(n_in, n_out)
            start += n_in * n_out
            out[f"b{k}"] = vector[start : start + n_out]
            start += n_out
        return out

    def move_to(self, storage: np.ndarray) -> None:
        """Keep the parameters in ``storage`` (a float vector as long as :attr:`flat`, shared
        memory say) from now on, with their present values."""
        if storage.shape != self.flat.shape:
            raise ValueError(f"storage of shape {storage.shape}, not {self.flat.shape}")
        storage[...] = self.flat
        self.flat = storage
        views = self.views(storage)
        layers = len(self.sizes) - 1
        self.weights = [views[f"W{k}"] for k in range(layers)]
        self.biases = [views[f"b{k}"] for k in range(layers)]

    # -- forward and backward ---------------------------------------------------------------

    def _act(self, z: np.ndarray, last: bool) -> np.ndarray:
        kind = self.output if last else self.hidden
        if kind == "sigmoid":
            return _sigmoid(z)
        if kind == "tanh":
            return np.tanh(z)
        return z

    def _act_grad(self, a: np.ndarray, last: bool) -> np.ndarray:
        """Derivative of the activation expressed through its output ``a``."""
        kind = self.output if last else self.hidden
        if kind == "sigmoid":
            return a * (1.0 - a)
        if kind == "tanh":
            return 1.0 - a * a
        return np.ones_like(a)

    def forward(self, x: np.ndarray) -> np.ndarray:
        """Network output (N, n_out) for inputs (N, n_in); a 1-D input gives a 1-D output."""
        a = np.asarray(x, dtype=float)
        single = a.ndim == 1
        a = np.atleast_2d(a)
        n = len(self.weights)
        for k, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            a = self._act(a @ w + b, k == n - 1)
        return a[0] if single else a

    def forward_all(self, x: np.ndarray) -> list[np.ndarray]:
        """Activations of every layer for a batch (N, n_in): ``[x, a_1, ..., output]``."""
        acts = [np.atleast_2d(np.asarray(x, dtype=float))]
        n = len(self.weights)
        for k, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            acts.append(self._act(acts[-1] @ w + b, k == n - 1))
        return acts

    def backward(
        self, acts: list[np.ndarray], d_out: np.ndarray
    ) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray]:
        """Back-propagate ``d_out`` = dL/d(output) (N, n_out) through :meth:`forward_all`'s
        activations; returns ``(dW, db, dL/dx)``."""
        n = len(self.weights)
        delta = d_out * self._act_grad(acts[-1], True)
        d_w: list[np.ndarray] = [np.empty(0)] * n
        d_b: list[np.ndarray] = [np.empty(0)] * n
        for k in range(n - 1, -1, -1):
            d_w[k] = acts[k].T @ delta
            d_b[k] = delta.sum(axis=0)
            delta = delta @ self.weights[k].T
            if k:
                delta = delta * self._act_grad(acts[k], False)
        return d_w, d_b, delta

    def input_gradient(self, acts: list[np.ndarray], d_out: np.ndarray) -> np.ndarray:
        """dL/dx alone (N, n_in): :meth:`backward`'s last result without the parameter
        gradients, for a network that only passes the gradient on (a distal teacher)."""
        delta = d_out * self._act_grad(acts[-1], True)
        for k in range(len(self.weights) - 1, -1, -1):
            delta = delta @ self.weights[k].T
            if k:
                delta = delta * self._act_grad(acts[k], False)
        return delta

    def flatten(self, d_w: list[np.ndarray], d_b: list[np.ndarray]) -> np.ndarray:
        """Per-layer arrays (gradients, say) laid out as :attr:`flat`."""
        return np.concatenate(
            [part.ravel() for pair in zip(d_w, d_b, strict=True) for part in pair]
        )

    def gradients(
        self, x: np.ndarray, target: np.ndarray, sample_weight: np.ndarray | None = None
    ) -> tuple[float, list[np.ndarray], list[np.ndarray]]:
        """Loss and its gradients ``(loss, dW, db)`` for one batch (see module docstring)."""
        acts = self.forward_all(x)
        target = np.atleast_2d(np.asarray(target, dtype=float))
        w_s = np.ones(len(target)) if sample_weight is None else np.asarray(sample_weight, float)
        w_s = w_s / w_s.sum()
        err = acts[-1] - target
        loss = 0.5 * float(np.sum(w_s[:, None] * err * err))
        d_w, d_b, _ = self.backward(acts, w_s[:, None] * err)
        return loss, d_w, d_b

    def sgd_step(
        self, x: np.ndarray, target: np.ndarray, learning_rate: float, weight: float = 1.0
    ) -> float:
        """One plain gradient step (online back-propagation, no momentum); returns the loss."""
        loss, d_w, d_b = self.gradients(x, target)
        step = learning_rate * weight
        for k in range(len(self.weights)):
            self.weights[k] -= step * d_w[k]
            self.biases[k] -= step * d_b[k]
        return loss

    # -- parameters -------------------------------------------------------------------------

    def params(self) -> dict[str, np.ndarray]:
        """Copies of all parameters as ``{"W0": ..., "b0": ..., "W1": ...}``."""
        out: dict[str, np.ndarray] = {}
        for k, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            out[f"W{k}"] = w.copy()
            out[f"b{k}"] = b.copy()
        return out

    def set_params(self, params: dict[str, np.ndarray]) -> None:
        """Load parameters produced by :meth:`params`; shapes must match ``sizes``."""
        for k in range(len(self.weights)):
            w = np.asarray(params[f"W{k}"], dtype=float)
            b = np.asarray(params[f"b{k}"], dtype=float)
            if w.shape != self.weights[k].shape or b.shape != self.biases[k].shape:
                raise ValueError(f"layer {k}: shape {w.shape} does not match {self.sizes}")
            self.weights[k][...] = w
            self.biases[k][...] = b

    def config(self) -> dict[str, object]:
        """JSON-able architecture: sizes and activations."""
        return {"sizes": list(self.sizes), "hidden": self.hidden, "output": self.output}

    @classmethod
    def from_config(cls, config: dict[str, object], params: dict[str, np.ndarray]) -> MLP:
        """Rebuild a network from :meth:`config` and :meth:`params`."""
        sizes = [int(s) for s in config["sizes"]]  # type: ignore[attr-defined]
        net = cls(sizes, str(config["hidden"]), str(config["output"]))
        net.set_params(params)
        return net


class Adam:
    """Adam optimiser (Kingma & Ba 2015) for an :class:`MLP`; state saved as arrays.

    The moments are vectors laid out as :attr:`MLP.flat`; :meth:`state` gives them per
    parameter array (``m/W0``, ``v/b1``, ...)."""

    def __init__(
        self,
        net: MLP,
        learning_rate: float = 1e-3,
        beta1: float = 0.9,
        beta2: float = 0.999,
        eps: float = 1e-8,
    ) -> None:
        self.net = net
        self.learning_rate = learning_rate
        self.beta1, self.beta2, self.eps = beta1, beta2, eps
        self._steps = np.zeros(1, dtype=np.int64)
        self.m = np.zeros_like(net.flat)
        self.v = np.zeros_like(net.flat)

    @property
    def t(self) -> int:
        """Updates made so far."""
        return int(self._steps[0])

    @t.setter
    def t(self, value: int) -> None:
        self._steps[0] = value

    def move_to(self, moments: np.ndarray, steps: np.ndarray) -> None:
        """Keep both moments in ``moments`` (shape (2, len(net.flat))) and the step count in
        ``steps`` (one int64) from now on, with their present values."""
        moments[0], moments[1], steps[0] = self.m, self.v, self.t
        self.m, self.v, self._steps = moments[0], moments[1], steps

    def step(
        self, x: np.ndarray, target: np.ndarray, sample_weight: np.ndarray | None = None
    ) -> float:
        """One Adam update on a minibatch; returns the batch loss before the update."""
        loss, d_w, d_b = self.net.gradients(x, target, sample_weight)
        self.apply(d_w, d_b)
        return loss

    def apply(self, d_w: list[np.ndarray], d_b: list[np.ndarray]) -> None:
        """One Adam update from given gradients (as returned by :meth:`MLP.backward`)."""
        self.t += 1
        lr = self.learning_rate * np.sqrt(1 - self.beta2**self.t) / (1 - self.beta1**self.t)
        grad = self.net.flatten(d_w, d_b)
        m, v = self.m, self.v
        m *= self.beta1
        m += (1 - self.beta1) * grad
        v *= self.beta2
        v += (1 - self.beta2) * grad * grad
        self.net.flat -= lr * m / (np.sqrt(v) + self.eps)

    def state(self) -> dict[str, np.ndarray]:
        """Optimiser state as arrays (moments per parameter array, and step count)."""
        out = {f"m/{k}": v.copy() for k, v in self.net.views(self.m).items()}
        out.update({f"v/{k}": v.copy() for k, v in self.net.views(self.v).items()})
        out["t"] = np.array(self.t)
        return out

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore :meth:`state`."""
        self.t = int(state["t"])
        for moment, prefix in ((self.m, "m/"), (self.v, "v/")):
            for k, part in self.net.views(moment).items():
                part[...] = np.asarray(state[prefix + k], dtype=float)
