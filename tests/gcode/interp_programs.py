"""Seeded generator of programs that run through the block interpreter's general path: O-word
loops (while, do, repeat), if/elseif/else, subroutine calls with arguments and return values,
numbered and named parameters, expressions, spindle, feed, unit, plane, offset and dwell codes.

Each program comes with its unrolled twin: the same moves as plain lines with every value
computed here in Python (the control flow and expressions resolved), which is what the
interpreter's output must match (tests/gcode/test_interp_equivalence.py)."""
from __future__ import annotations

import random

TOOLS = {1: (0.010, 0.006), 2: (0.025, 0.003)}


def _num(x: float) -> str:
    return repr(float(x))


class _Gen:
    def __init__(self, seed: int):
        self.r = random.Random(seed)
        self.prog: list[str] = []      # the program with control flow
        self.flat: list[str] = []      # its unrolled twin
        self.depth = 0

    # one motion or modal line, identical in both programs (values given as literals)
    def plain(self) -> None:
        r = self.r
        k = r.random()
        if k < 0.35:
            line = f"G1 X{_num(r.randint(-40, 40) / 8)} Y{_num(r.randint(-40, 40) / 8)}"
        elif k < 0.45:
            line = f"G0 Z{_num(r.randint(0, 16) / 4)}"
        elif k < 0.55:
            rad = r.randint(1, 8) / 4
            line = f"G91 G{r.choice((2, 3))} X{_num(2 * rad)} Y0 I{_num(rad)} J0\nG90 G1"
        elif k < 0.6:
            line = f"G1 F{r.randint(50, 900)}"
        elif k < 0.66:
            line = r.choice(("M3 S1000", "M4 S2500", "M5", "M3 S300", "M19 R90", "M3 S0"))
        elif k < 0.7:
            line = r.choice(("G61", "G64 P0.01", "G64", "G61.1"))
        elif k < 0.74:
            line = f"G4 P{_num(r.randint(1, 8) / 8)}"
        elif k < 0.78:
            line = r.choice(("G54", "G55", "G92 X1 Y2", "G92.1", "G10 L2 P2 X3 Y-1 Z0.5 R15"))
        elif k < 0.82:
            line = r.choice(("T1 M6 G43", "T2 M6 G43 H2", "G49", "M61 Q1 G43"))
        elif k < 0.86:
            line = r.choice(("M7", "M8", "M9", "(MSG, here)", "G17", "M62 P1", "M100 P3"))
        elif k < 0.9:
            line = f"G91 G1 X{_num(r.randint(-8, 8) / 16)} A{_num(r.randint(-30, 30))}\nG90"
        elif k < 0.94:
            line = r.choice(("G95 F0.1", "G94 F300", "G93 G1 X1 Y1 F30\nG94 F300"))
        else:
            line = f"G18 G91 G2 Z{_num(1.0)} X0 K{_num(0.5)} I0\nG90 G17 G1"
        if "G95" in line:
            line = "M3 S1200\n" + line + "\nG1 X0.5\nG94 F300"
        for ln in line.split("\n"):
            self.prog.append(ln)
            self.flat.append(ln)

    def move_expr(self, env: dict) -> None:
        """A move whose values are expressions of the loop counters (evaluated here too)."""
        r = self.r
        names = list(env)
        if not names:
            return self.plain()
        a = r.choice(names)
        c = r.randint(1, 5)
        kind = r.choice(("add", "mul", "sin", "mod", "named"))
        if kind == "add":
            text, val = f"[{a[0]} + {c}]", env[a] + c
        elif kind == "mul":
            text, val = f"[{a[0]} * {c} / 4]", env[a] * c / 4
        elif kind == "sin":
            import math
            text, val = f"[SIN[{a[0]} * 10] * {c}]", math.sin(math.radians(env[a] * 10)) * c
        elif kind == "mod":
            text, val = f"[{a[0]} MOD 3]", env[a] % 3
        else:
            self.prog.append(f"#<_g{c}> = [{a[0]} + 0.5]")
            text, val = f"#<_g{c}>", env[a] + 0.5
        axis = r.choice("XYZ")
        self.prog.append(f"G1 {axis}{text}")
        self.flat.append(f"G1 {axis}{_num(val)}")

    def body(self, env: dict, budget: int) -> None:
        r = self.r
        for _ in range(budget):
            k = r.random()
            if self.depth < 2 and k < 0.15:
                self.while_loop(env)
            elif self.depth < 2 and k < 0.25:
                self.repeat_loop(env)
            elif self.depth < 2 and k < 0.32:
                self.if_chain(env)
            elif k < 0.40 and self.depth < 3:
                self.call(env)
            elif k < 0.65:
                self.move_expr(env)
            else:
                self.plain()

    def _counter(self) -> int:
        return 100 + self.depth * 7 + self.r.randint(0, 5)

    def while_loop(self, env: dict) -> None:
        n = self._counter()
        label = 2000 + len(self.prog)
        count = self.r.randint(1, 4)
        self.prog += [f"#{n} = 0", f"o{label} while [#{n} LT {count}]"]
        self.depth += 1
        saved = self.r.getstate()
        for i in range(count):
            env2 = dict(env)
            env2[(f"#{n}", n)] = float(i)
            # the body is generated once; its unrolled copies are the same text per pass
            self.r.setstate(saved)
            mark = len(self.prog)
            self.body(env2, self.r.randint(1, 3))
            if i < count - 1:
                del self.prog[mark:]         # only the first pass's text stays in the program
        self.depth -= 1
        self.prog += [f"#{n} = [#{n} + 1]", f"o{label} endwhile"]

    def repeat_loop(self, env: dict) -> None:
        label = 5000 + len(self.prog)
        count = self.r.randint(1, 3)
        self.prog.append(f"o{label} repeat [{count}]")
        self.depth += 1
        saved = self.r.getstate()
        for i in range(count):
            self.r.setstate(saved)
            mark = len(self.prog)
            self.body(env, self.r.randint(1, 2))
            if i < count - 1:
                del self.prog[mark:]
        self.depth -= 1
        self.prog.append(f"o{label} endrepeat")

    def if_chain(self, env: dict) -> None:
        label = 8000 + len(self.prog)
        v = self.r.randint(0, 2)
        n = 150 + self.depth
        self.prog += [f"#{n} = {v}", f"o{label} if [#{n} EQ 0]"]
        self.flat_branch(env, v == 0)
        self.prog.append(f"o{label} elseif [#{n} EQ 1]")
        self.flat_branch(env, v == 1)
        self.prog.append(f"o{label} else")
        self.flat_branch(env, v == 2)
        self.prog.append(f"o{label} endif")

    def flat_branch(self, env: dict, taken: bool) -> None:
        mark_f = len(self.flat)
        self.depth += 1
        self.body(env, self.r.randint(1, 2))
        self.depth -= 1
        if not taken:
            del self.flat[mark_f:]

    def call(self, env: dict) -> None:
        """A call of one of the subroutines defined at the top: its moves use its arguments."""
        sub = self.r.randint(0, 2)
        a = float(self.r.randint(-8, 8)) / 4
        self.prog.append(f"o{900 + sub} call [{_num(a)}] [{_num(a * 2)}]")
        self.flat += self._sub_flat(sub, a, a * 2)
        if sub == 2:                         # a return value
            self.prog.append("G1 Z#<_value>")
            self.flat.append(f"G1 Z{_num(a + a * 2)}")

    SUBS = {
        0: ["o900 sub", "G1 X#1 Y#2", "#<t> = [#1 * 2]", "G1 X#<t>", "o900 endsub"],
        1: ["o901 sub", "#3 = 0", "o911 while [#3 LT 2]", "G91 G1 X[#1 / 4] Y[#3]", "G90",
            "#3 = [#3 + 1]", "o911 endwhile", "o901 endsub"],
        2: ["o902 sub", "o912 if [#1 GT 0]", "G0 Y#1", "o912 else", "G0 Y[0 - #1]", "o912 endif",
            "o902 return [#1 + #2]", "o902 endsub"],
    }

    @staticmethod
    def _sub_flat(sub: int, a: float, b: float) -> list[str]:
        if sub == 0:
            return [f"G1 X{_num(a)} Y{_num(b)}", f"G1 X{_num(a * 2)}"]
        if sub == 1:
            out = []
            for i in range(2):
                out += [f"G91 G1 X{_num(a / 4)} Y{_num(float(i))}", "G90"]
            return out
        return [f"G0 Y{_num(a if a > 0 else 0 - a)}"]


def program(seed: int) -> tuple[str, str]:
    """(program with control flow, its unrolled twin) for ``seed``."""
    g = _Gen(seed)
    head = [r for s in sorted(_Gen.SUBS) for r in _Gen.SUBS[s]]
    start = ["G21 G90 G17 G94 F400", "M3 S800"]
    g.prog += head + start
    g.flat += start
    g.body({}, g.r.randint(4, 10))
    g.prog.append("M2")
    g.flat.append("M2")
    return "\n".join(g.prog) + "\n", "\n".join(g.flat) + "\n"
