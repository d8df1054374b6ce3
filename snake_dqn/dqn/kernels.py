"""The fast engine's compiled kernels (numba): an MLP state-action network evaluated for every action,
and one minibatch update (targets, loss gradient, backward pass) in one call per update.

The network is the state-action MLP of §4.3 with its seed axis: weights (K, fan_in, fan_out),
biases (K, 1, fan_out), passed as tuples of those arrays. Two things make these kernels cheaper than
the same algebra as array operations:

- the first layer is W_s s + W_a a + b: for the all-actions evaluation W_s s + b is computed once
  per state and each action adds its own precomputed column W_a a (the 8 actions no longer repeat the
  state's part); hidden units a ReLU zeroed are skipped in the next layer;
- one call does a whole update for every seed (no per-operation call overhead, no intermediate
  arrays), so a one-seed run pays the interpreter once per update instead of some forty times.

Everything is float32 in the order written here; the torch engine (autograd, torch.optim) is the
reference these are checked against (tests/test_torch_engine.py: one update equal to 1e-6).
Compiled on first use and cached next to this file (numba's cache=True), so a run pays the compile
time (a few seconds) once per machine.
"""

from __future__ import annotations

import numba as nb
import numpy as np

_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}


@nb.njit(**_JIT)
def _first_layer_state(w0, b0, k, states, scale):
    """(rows, width) W_s s + b of each state row (scaled by `scale`): the first layer's state part."""
    rows, n_state = states.shape
    width = w0.shape[2]
    out = np.empty((rows, width), np.float32)
    for r in range(rows):
        for j in range(width):
            out[r, j] = b0[k, 0, j]
        for i in range(n_state):
            c = states[r, i] * scale[i]
            for j in range(width):
                out[r, j] += c * w0[k, i, j]
    return out


@nb.njit(**_JIT)
def _first_layer_actions(w0, k, n_state, actions_scaled):
    """(n_actions, width) W_a a of every action (scaled joint velocities): the first layer's action part."""
    n_actions, n_joint = actions_scaled.shape
    width = w0.shape[2]
    out = np.zeros((n_actions, width), np.float32)
    for a in range(n_actions):
        for i in range(n_joint):
            c = actions_scaled[a, i]
            for j in range(width):
                out[a, j] += c * w0[k, n_state + i, j]
    return out


@nb.njit(**_JIT)
def _relu_sum(state_part, action_part, state_of_row, action_of_row):
    """(rows, width) relu(state part of row's state + action part of row's action): the first
    hidden layer of (state, action) pairs from the two parts, without the pairs' matmul."""
    rows, width = state_of_row.shape[0], state_part.shape[1]
    out = np.empty((rows, width), np.float32)
    for r in range(rows):
        s, a = state_of_row[r], action_of_row[r]
        for j in range(width):
            h = state_part[s, j] + action_part[a, j]
            out[r, j] = h if h > 0.0 else 0.0
    return out


@nb.njit(**_JIT)
def _later_layers(weights, biases, k, h):
    """Q (rows,) from the first hidden layer's output h (rows, width): every later layer, one
    matrix product each (BLAS), ReLU but on the last."""
    n_layers = len(weights)
    for layer in range(1, n_layers):
        h = _layer(weights, biases, k, layer, h)
    return h[:, 0].copy()


@nb.njit(**_JIT)
def _layer(weights, biases, k, layer, h):
    """Layer `layer` of seed k on h (rows, fan_in): h W + b (one BLAS product), ReLU but on the last."""
    last = layer + 1 == len(weights)
    out = np.dot(h, weights[layer][k])
    b = biases[layer]
    rows, width = out.shape
    for r in range(rows):
        for j in range(width):
            v = out[r, j] + b[k, 0, j]
            out[r, j] = v if (v > 0.0 or last) else 0.0
    return out


@nb.njit(**_JIT)
def _pair_index(n_states, n_actions):
    """Row r of the all-actions evaluation is state r // n_actions and action r % n_actions."""
    states = np.empty(n_states * n_actions, np.int64)
    actions = np.empty(n_states * n_actions, np.int64)
    for r in range(n_states * n_actions):
        states[r], actions[r] = r // n_actions, r % n_actions
    return states, actions


@nb.njit(**_JIT)
def _all_actions(weights, biases, k, states, scale, action_part, pair_states, pair_actions):
    """(n_states, n_actions) Q(s, a) of every action at each state, for seed k."""
    n_actions = action_part.shape[0]
    state_part = _first_layer_state(weights[0], biases[0], k, states, scale)
    h = _relu_sum(state_part, action_part, pair_states, pair_actions)
    return _later_layers(weights, biases, k, h).reshape(states.shape[0], n_actions)


@nb.njit(**_JIT)
def all_q_values(weights, biases, obs, scale, actions_scaled, out):
    """out (K, B, n_actions) = Q(s, a) of every action for obs (K, B, n_state)."""
    n_seeds, batch, n_state = obs.shape
    pair_states, pair_actions = _pair_index(batch, actions_scaled.shape[0])
    for k in range(n_seeds):
        action_part = _first_layer_actions(weights[0], k, n_state, actions_scaled)
        out[k] = _all_actions(weights, biases, k, obs[k], scale, action_part, pair_states, pair_actions)


@nb.njit(**_JIT)
def _next_values(
    online,
    online_b,
    target,
    target_b,
    k,
    next_states,
    masks,
    use_mask,
    double,
    scale,
    actions_scaled,
    pair_states,
    pair_actions,
):
    """(B,) max_a' Q-hat(s', a') (a' among the allowed when masking), or with double
    Q-hat(s', argmax_a' Q(s', a')); -inf where no action is allowed."""
    n_state, batch = next_states.shape[1], next_states.shape[0]
    use_online = online if double else target
    use_online_b = online_b if double else target_b
    action_part = _first_layer_actions(use_online[0], k, n_state, actions_scaled)
    q = _all_actions(use_online, use_online_b, k, next_states, scale, action_part, pair_states, pair_actions)
    values = np.empty(batch, np.float32)
    chosen = np.zeros(batch, np.int64)
    for j in range(batch):
        best = -np.inf
        for a in range(q.shape[1]):
            if use_mask and not masks[j, a]:
                continue
            if q[j, a] > best:
                best, chosen[j] = q[j, a], a
        values[j] = best
    if not double:
        return values
    # Q-hat at the chosen action only (each row of the network is computed on its own)
    target_part = _first_layer_state(target[0], target_b[0], k, next_states, scale)
    h = _relu_sum(
        target_part, _first_layer_actions(target[0], k, n_state, actions_scaled), np.arange(batch), chosen
    )
    chosen_values = _later_layers(target, target_b, k, h)
    for j in range(batch):
        values[j] = chosen_values[j] if values[j] > -np.inf else -np.inf
    return values


@nb.njit(**_JIT)
def _forward_keep(weights, biases, k, x):
    """Q (rows,) of state-action inputs x (rows, n_in), and every layer's input (for the backward)."""
    n_layers = len(weights)
    inputs = [x]
    h = x
    for layer in range(n_layers):
        h = _layer(weights, biases, k, layer, h)
        if layer + 1 < n_layers:
            inputs.append(h)
    return h[:, 0].copy(), inputs


@nb.njit(**_JIT)
def _backward(weights, k, inputs, d_q, grad_w, grad_b):
    """The gradient of sum(d_q * Q) for seed k, written into grad_w[layer][k], grad_b[layer][k]."""
    delta = d_q.reshape(d_q.shape[0], 1)
    for layer in range(len(weights) - 1, -1, -1):
        x = inputs[layer]
        grad_w[layer][k] = np.dot(x.T, delta)
        grad_b[layer][k, 0] = delta.sum(axis=0)
        if layer > 0:
            delta = np.dot(delta, weights[layer][k].T)
            rows, width = delta.shape
            for r in range(rows):
                for j in range(width):
                    if x[r, j] <= 0.0:  # x = relu(previous layer): no gradient where it was cut
                        delta[r, j] = 0.0


@nb.njit(**_JIT)
def minibatch_update(online, online_b, target, target_b, grad_w, grad_b, observations, actions,
                     rewards, next_observations, discounts, next_masks, use_mask, index, scale,
                     actions_scaled, double, huber, td_out, q_out):  # fmt: skip
    """One minibatch step's gradient for every seed, the minibatch gathered from D by `index` (K, B):
    y = r + discount * next value (Q-hat's max, or Double DQN's), Q(s, a), and the gradient of the
    minibatch mean of (y - Q)^2 (or of Huber(y - Q), delta 1) written into grad_w / grad_b.
    td_out, q_out (K, B) get y - Q and Q."""
    n_seeds, batch = index.shape
    n_state = observations.shape[2]
    n_actions, n_joint = actions_scaled.shape
    pair_states, pair_actions = _pair_index(batch, n_actions)
    x = np.empty((batch, n_state + n_joint), np.float32)
    next_states = np.empty((batch, n_state), np.float32)
    masks = np.ones((batch, n_actions), np.bool_)
    y = np.empty(batch, np.float32)
    for k in range(n_seeds):
        _gather(k, index, observations, actions, next_observations, next_masks, use_mask, scale,
                actions_scaled, x, next_states, masks)  # fmt: skip
        values = _next_values(online, online_b, target, target_b, k, next_states, masks, use_mask,
                              double, scale, actions_scaled, pair_states, pair_actions)  # fmt: skip
        _td_target(k, index, rewards, discounts, values, y)
        q, inputs = _forward_keep(online, online_b, k, x)
        d_q = _loss_gradient(y, q, huber, td_out[k], q_out[k])
        _backward(online, k, inputs, d_q, grad_w, grad_b)


@nb.njit(**_JIT)
def td_targets(online, online_b, target, target_b, observations, actions, rewards, next_observations,
               discounts, next_masks, use_mask, index, scale, actions_scaled, double, y_out):  # fmt: skip
    """y_out (K, B) = the TD targets of the minibatch gathered from D by `index` (K, B), as
    minibatch_update computes them (the per-sample update takes all its steps towards these)."""
    n_seeds, batch = index.shape
    n_state = next_observations.shape[2]
    n_actions, n_joint = actions_scaled.shape
    pair_states, pair_actions = _pair_index(batch, n_actions)
    x = np.empty((batch, n_state + n_joint), np.float32)
    next_states = np.empty((batch, n_state), np.float32)
    masks = np.ones((batch, n_actions), np.bool_)
    for k in range(n_seeds):
        _gather(k, index, observations, actions, next_observations, next_masks, use_mask, scale,
                actions_scaled, x, next_states, masks)  # fmt: skip
        values = _next_values(online, online_b, target, target_b, k, next_states, masks, use_mask,
                              double, scale, actions_scaled, pair_states, pair_actions)  # fmt: skip
        _td_target(k, index, rewards, discounts, values, y_out[k])


@nb.njit(**_JIT)
def target_update(online, online_b, grad_w, grad_b, observations, actions, index, scale, actions_scaled,
                  y, huber, td_out, q_out):  # fmt: skip
    """The gradient of the minibatch mean loss of Q(s, a) towards given targets y (K, B) for every
    seed, (s, a) gathered from D by `index` (K, B): the per-sample update calls it with one column
    of index and y. td_out, q_out (K, B) get y - Q and Q."""
    n_seeds, batch = index.shape
    n_state = observations.shape[2]
    n_actions, n_joint = actions_scaled.shape
    x = np.empty((batch, n_state + n_joint), np.float32)
    next_states = np.empty((batch, n_state), np.float32)
    masks = np.ones((1, 1), np.bool_)
    for k in range(n_seeds):
        _gather(k, index, observations, actions, observations, masks.reshape(1, 1, 1), False, scale,
                actions_scaled, x, next_states, masks)  # fmt: skip
        q, inputs = _forward_keep(online, online_b, k, x)
        d_q = _loss_gradient(y[k], q, huber, td_out[k], q_out[k])
        _backward(online, k, inputs, d_q, grad_w, grad_b)


@nb.njit(**_JIT)
def q_taken(online, online_b, observations, actions, index, scale, actions_scaled, q_out):
    """q_out (K, B) = Q(s, a) of the minibatch gathered from D by `index` (K, B)."""
    n_seeds, batch = index.shape
    n_state = observations.shape[2]
    n_actions, n_joint = actions_scaled.shape
    x = np.empty((batch, n_state + n_joint), np.float32)
    next_states = np.empty((batch, n_state), np.float32)
    masks = np.ones((1, 1), np.bool_)
    for k in range(n_seeds):
        _gather(k, index, observations, actions, observations, masks.reshape(1, 1, 1), False, scale,
                actions_scaled, x, next_states, masks)  # fmt: skip
        q_out[k] = _forward_keep(online, online_b, k, x)[0]


@nb.njit(**_JIT)
def _gather(k, index, observations, actions, next_observations, next_masks, use_mask, scale,
            actions_scaled, x, next_states, masks):  # fmt: skip
    """Seed k's minibatch from D: x (B, n_in) the scaled state-action inputs, next_states (B, n_state)
    and (masking) the allowed actions at each s' into masks (B, n_actions)."""
    n_state, n_joint = observations.shape[2], actions_scaled.shape[1]
    for j in range(index.shape[1]):
        row = index[k, j]
        for i in range(n_state):
            next_states[j, i] = next_observations[k, row, i]
            x[j, i] = observations[k, row, i] * scale[i]
        for i in range(n_joint):
            x[j, n_state + i] = actions_scaled[actions[k, row], i]
        if use_mask:
            for a in range(masks.shape[1]):
                masks[j, a] = next_masks[k, row, a]


@nb.njit(**_JIT)
def _td_target(k, index, rewards, discounts, values, y):
    """y (B,) = r + discount * next value of seed k's minibatch: the TD target, written once."""
    for j in range(index.shape[1]):
        row = index[k, j]
        y[j] = rewards[k, row] + discounts[k, row] * values[j]


@nb.njit(**_JIT)
def _loss_gradient(y, q, huber, td_out, q_out):
    """d loss / d Q (B,) of the minibatch mean of (y - Q)^2, or of Huber(y - Q) with delta 1:
    the loss, written once; td_out, q_out (B,) get y - Q and Q."""
    batch = y.shape[0]
    inv_batch = np.float32(1.0) / np.float32(batch)
    d_q = np.empty(batch, np.float32)
    for j in range(batch):
        error = np.float32(y[j] - q[j])
        td_out[j], q_out[j] = error, q[j]
        if huber:
            d_q[j] = -min(max(error, np.float32(-1.0)), np.float32(1.0)) * inv_batch
        else:
            d_q[j] = np.float32(-2.0) * error * inv_batch
    return d_q


@nb.njit(**_JIT)
def rmsprop_step(parameters, grad, square_avg, lr, alpha, eps):
    """torch.optim.RMSprop without momentum or centering: v <- alpha v + (1 - alpha) g^2;
    p <- p - lr g / (sqrt(v) + eps), elementwise (so one call steps every seed's parameters); each
    element's arithmetic in double precision, stored in the arrays' own."""
    one_minus = 1.0 - alpha
    for i in range(parameters.shape[0]):
        g = grad[i]
        v = alpha * square_avg[i] + one_minus * g * g
        square_avg[i] = v
        parameters[i] -= lr * g / (np.sqrt(v) + eps)


@nb.njit(**_JIT)
def adam_step(parameters, grad, exp_avg, exp_avg_sq, step_size, bias2_sqrt, beta1, beta2, eps):
    """torch.optim.Adam without weight decay or amsgrad, elementwise: m <- b1 m + (1 - b1) g;
    v <- b2 v + (1 - b2) g^2; p <- p - step_size m / (sqrt(v) / bias2_sqrt + eps), where
    step_size = lr / (1 - b1^t) and bias2_sqrt = sqrt(1 - b2^t); double-precision arithmetic as
    rmsprop_step."""
    c1, c2 = 1.0 - beta1, 1.0 - beta2
    for i in range(parameters.shape[0]):
        g = grad[i]
        m = beta1 * exp_avg[i] + c1 * g
        v = beta2 * exp_avg_sq[i] + c2 * g * g
        exp_avg[i], exp_avg_sq[i] = m, v
        parameters[i] -= step_size * m / (np.sqrt(v) / bias2_sqrt + eps)
