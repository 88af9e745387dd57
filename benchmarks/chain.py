"""Problem files of the benchmark chain: N masses, each joined to the next by
a spring and a damper, the last to ground, a step force on the first, the
displacement of the last as output."""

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


if __name__ == "__main__":
    print(chain_toml(int(sys.argv[1]), len(sys.argv) > 2 and sys.argv[2] == "numeric"))
