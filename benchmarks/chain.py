"""Problem files of the benchmark chain: N masses, each joined to the next by
a spring and a damper, the last to ground, a step force on the first, the
displacement of the last as output; and of the benchmark ladder: a step
voltage source, N sections of a series resistor and a capacitor to ground,
a load resistor across the last capacitor (2N + 2 elements), the last
capacitor's voltage as output."""

import sys


def chain_toml(n, numeric=False):
    lines = [f'title = "Chain of {n} masses"', "", "[parameters]"]
    for i in range(1, n + 1):
        if numeric:
            lines += [f"m{i} = {1 + i % 3}", f"k{i} = {10 * i}", f"b{i} = {1 + (i % 2)}"]
        else:
            lines += [f'm{i} = "m{i}"', f'k{i} = "k{i}"', f'b{i} = "b{i}"']
    lines.append('F = 1' if numeric else 'F = "F"')
    lines += ["", "[[element]]", 'kind = "force_source"', 'name = "F"', 'nodes = ["g", "n1"]',
              'input = "step"']
    for i in range(1, n + 1):
        nxt = f"n{i + 1}" if i < n else "g"
        lines += ["", "[[element]]", 'kind = "mass"', f'name = "m{i}"', f'nodes = ["n{i}"]']
        lines += ["", "[[element]]", 'kind = "spring"', f'name = "k{i}"',
                  f'nodes = ["n{i}", "{nxt}"]']
        lines += ["", "[[element]]", 'kind = "damper"', f'name = "b{i}"',
                  f'nodes = ["n{i}", "{nxt}"]']
    lines += ["", "[solve]", f'outputs = ["x_m{n}"]', ""]
    return "\n".join(lines)


def ladder_toml(n):
    lines = [f'title = "RC ladder of {n} sections"', "", "[parameters]", "V = 1"]
    for i in range(1, n + 1):
        lines += [f"R{i} = {1 + i % 3}", f'C{i} = "1/{1 + i % 2}"']
    lines.append("RL = 10")
    lines += ["", "[[element]]", 'kind = "voltage_source"', 'name = "V"', 'nodes = ["g", "n0"]',
              'input = "step"']
    for i in range(1, n + 1):
        lines += ["", "[[element]]", 'kind = "resistor"', f'name = "R{i}"',
                  f'nodes = ["n{i - 1}", "n{i}"]']
        lines += ["", "[[element]]", 'kind = "capacitor"', f'name = "C{i}"', f'nodes = ["n{i}"]']
    lines += ["", "[[element]]", 'kind = "resistor"', 'name = "RL"', f'nodes = ["n{n}", "g"]']
    lines += ["", "[solve]", f'outputs = ["v_C{n}"]', ""]
    return "\n".join(lines)


if __name__ == "__main__":
    if sys.argv[1] == "ladder":
        print(ladder_toml(int(sys.argv[2])))
    else:
        print(chain_toml(int(sys.argv[1]), len(sys.argv) > 2 and sys.argv[2] == "numeric"))
