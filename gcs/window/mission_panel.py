"""The mission panel: the instruction, its translation (STL in paper notation, the model's
reasoning, the atoms and the regions they ground to, the safety terms the station added), the
STL (editable, re-checked as typed), Plan, and for an infeasible mission the diagnosis with the
advisor's choice per event (safety rows locked), Apply and the diff of the repaired STL."""
from __future__ import annotations

import difflib
import html
import re
from typing import Sequence

from PySide6.QtCore import Qt
from PySide6.QtGui import QColor, QTextCharFormat, QTextCursor
from PySide6.QtWidgets import (
    QComboBox,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QPlainTextEdit,
    QPushButton,
    QTableWidget,
    QTableWidgetItem,
    QTextEdit,
    QVBoxLayout,
    QWidget,
)

from skyspec.planner.advisor import MODES

LOCKED = "never relaxed (safety)"
UNCERTAIN = QColor("#f5b041")


class InstructionBox(QPlainTextEdit):
    """The operator's instruction. ``set_instruction`` fills it from another input (speech) and
    marks the words that input was unsure of; typing clears the marks."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setPlaceholderText("Type the mission, e.g. 'Search the three rescue areas within 60 seconds, "
                                "avoiding all no-fly zones.'")
        self.setFixedHeight(70)
        self._uncertain: tuple[str, ...] = ()
        self.textChanged.connect(self._typed)
        self._filling = False

    def text(self) -> str:
        """The instruction as typed, trimmed."""
        return self.toPlainText().strip()

    def set_instruction(self, text: str, uncertain: Sequence[str] = ()) -> None:
        """Fill in an instruction, marking the words the speech recogniser was unsure of."""
        self._filling = True
        self.setPlainText(text)
        self._filling = False
        self._uncertain = tuple(w for w in uncertain if w)
        marks = []
        for word in self._uncertain:
            for m in re.finditer(r"(?<!\w)" + re.escape(word) + r"(?!\w)", text):
                sel = QTextEdit.ExtraSelection()
                fmt = QTextCharFormat()
                fmt.setBackground(UNCERTAIN)
                fmt.setUnderlineStyle(QTextCharFormat.UnderlineStyle.WaveUnderline)
                fmt.setUnderlineColor(QColor("#c0392b"))
                fmt.setToolTip("the speech recogniser was unsure of this word")
                sel.format = fmt
                cur = QTextCursor(self.document())
                cur.setPosition(m.start())
                cur.setPosition(m.end(), QTextCursor.MoveMode.KeepAnchor)
                sel.cursor = cur
                marks.append(sel)
        self.setExtraSelections(marks)

    def marked_words(self) -> list[str]:
        """The words marked as unsure now (typing clears the marks)."""
        return [s.cursor.selectedText() for s in self.extraSelections()]

    def _typed(self) -> None:
        if not self._filling and self._uncertain:
            self._uncertain = ()
            self.setExtraSelections([])


class MissionPanel(QWidget):
    """The mission's side: instruction, translation and its reasoning, the STL and its check, repair choices."""
    def __init__(self, parent=None):
        super().__init__(parent)
        self.instruction = InstructionBox()
        self.translate_button = QPushButton("Translate")
        self._inputs = QVBoxLayout()          # the instruction's input widgets (push-to-talk goes here)
        self._inputs.addWidget(self.translate_button)
        self._inputs.addStretch(1)
        row = QHBoxLayout()
        row.addWidget(self.instruction, 1)
        row.addLayout(self._inputs)

        self.stl = QLineEdit()
        self.stl.setPlaceholderText("STL, e.g. F[0:60](R_s1) & G[0:60](~R_nf1)")
        self.paper = QLabel("-")
        self.paper.setTextInteractionFlags(Qt.TextSelectableByMouse)
        self.paper.setWordWrap(True)
        self.check = QLabel("")
        self.check.setWordWrap(True)
        self.reasoning = QPlainTextEdit()
        self.reasoning.setReadOnly(True)
        self.reasoning.setPlaceholderText("the translator's reasoning")
        self.reasoning.setMaximumHeight(70)
        self.atoms = QTableWidget(0, 3)
        self.atoms.setHorizontalHeaderLabels(["said", "grounded to", "kind"])
        self.atoms.horizontalHeader().setStretchLastSection(True)
        self.atoms.setMaximumHeight(150)
        self.safety = QLabel("")
        self.safety.setWordWrap(True)

        self.plan_button = QPushButton("Plan")
        self.plan_result = QLabel("")
        self.plan_result.setWordWrap(True)
        self.choices = QTableWidget(0, 4)
        self.choices.setHorizontalHeaderLabels(["event", "(mu, sigma, O, R)", "repair", "why"])
        self.choices.horizontalHeader().setStretchLastSection(True)
        self.choices.setMinimumHeight(150)
        self.choices.setWordWrap(True)
        self.apply_button = QPushButton("Apply repair")
        self.apply_button.setEnabled(False)
        self.diff = QLabel("")
        self.diff.setWordWrap(True)
        self.diff.setTextFormat(Qt.RichText)
        self._conflicts: tuple = ()

        lay = QVBoxLayout(self)
        box = QGroupBox("Instruction")
        b = QVBoxLayout(box)
        b.addLayout(row)
        lay.addWidget(box)
        box = QGroupBox("Translation")
        b = QVBoxLayout(box)
        b.addWidget(QLabel("STL (editable):"))
        b.addWidget(self.stl)
        b.addWidget(self.check)
        b.addWidget(self.paper)
        b.addWidget(self.reasoning)
        b.addWidget(self.atoms)
        b.addWidget(self.safety)
        lay.addWidget(box)
        box = QGroupBox("Plan")
        b = QVBoxLayout(box)
        b.addWidget(self.plan_button)
        b.addWidget(self.plan_result)
        b.addWidget(self.choices)
        b.addWidget(self.apply_button)
        b.addWidget(self.diff)
        lay.addWidget(box, 1)

    def add_input_widget(self, widget: QWidget) -> None:
        """Another way to fill the instruction (the push-to-talk button of the speech issue):
        placed beside the box, above Translate. It fills the box with
        ``self.instruction.set_instruction(text, uncertain_words)``."""
        self._inputs.insertWidget(0, widget)

    # ------------------------------------------------------------------ rendering

    def show_translation(self, d: dict) -> None:
        """Show the translator's reasoning and its atoms with the regions they bound to."""
        self.reasoning.setPlainText(d.get("think") or "")
        atoms = d.get("atoms") or []
        self.atoms.setRowCount(len(atoms))
        for i, a in enumerate(atoms):
            for j, text in enumerate((a["name"], ", ".join(a["regions"]) or "(not grounded)", a.get("kind") or "")):
                self.atoms.setItem(i, j, QTableWidgetItem(text))
        added = d.get("added_safety") or []
        unused = d.get("unused_words") or []
        lines = []
        if added:
            lines.append("Safety terms the station added: " + ", ".join(added))
        if unused:
            lines.append("Words the translation does not account for: " + ", ".join(unused))
        self.safety.setText("\n".join(lines) or "The station added no safety terms.")

    def show_check(self, paper: str | None, error: str | None) -> None:
        """Show the STL's check against the world: its paper notation, or the error in red."""
        if error:
            self.check.setText(f"<span style='color:#c0392b'>{html.escape(error, quote=False)}</span>")
            self.paper.setText("-")
        else:
            self.check.setText("<span style='color:#1e8449'>STL checked against the world</span>")
            self.paper.setText(paper or "-")

    def show_diagnosis(self, result) -> None:
        """The repair proposal: one row per conflicting event, its advised choice editable unless safety."""
        diag = result.diagnosis
        self._conflicts = diag.conflicts if diag is not None else ()
        chosen = {c.node_id: c for c in result.choices}
        self.choices.setRowCount(len(self._conflicts))
        for row, c in enumerate(self._conflicts):
            mu, sigma, op, role = c.tuple
            self.choices.setItem(row, 0, QTableWidgetItem(f"{c.node_id} {c.predicate}"))
            self.choices.setItem(row, 1, QTableWidgetItem(f"({mu}, {list(sigma) if sigma else '-'}, {op}, {role})"))
            if c.role == "safety":
                self.choices.setItem(row, 2, QTableWidgetItem(LOCKED))
                self.choices.setItem(row, 3, QTableWidgetItem("safety constraints are never relaxed"))
                continue
            box = QComboBox()
            box.addItems(list(MODES))
            ch = chosen.get(c.node_id)
            if ch is not None:
                box.setCurrentText(ch.mode)
                box.setProperty("advised", ch.mode)
                self.choices.setItem(row, 3, QTableWidgetItem(f"{ch.reason} [{ch.source}]"))
            self.choices.setCellWidget(row, 2, box)
        for col, width in enumerate((110, 150, 150)):   # the choice stays in view; the tuple's tooltip has it all
            self.choices.setColumnWidth(col, width)
        for row in range(self.choices.rowCount()):
            item = self.choices.item(row, 1)
            if item is not None:
                item.setToolTip(item.text())
        text = result.message
        if result.status == "repaired":
            text += f"\nproposed: {result.repaired.dataset}"
        self.plan_result.setText(text)
        self.apply_button.setEnabled(result.status == "repaired" or bool(self._conflicts))

    def overrides(self) -> dict[str, str]:
        """Choices the operator changed from the advisor's, keyed by event node id."""
        out = {}
        for row, c in enumerate(self._conflicts):
            box = self.choices.cellWidget(row, 2)
            if isinstance(box, QComboBox) and box.currentText() != box.property("advised"):
                out[c.node_id] = box.currentText()
        return out

    def clear_diagnosis(self) -> None:
        """Empty the repair choices."""
        self._conflicts = ()
        self.choices.setRowCount(0)
        self.apply_button.setEnabled(False)

    def show_diff(self, before: str, after: str, changes: Sequence[str]) -> None:
        """Show the repaired STL as a diff against the one before, with each change."""
        self.diff.setText("Repaired STL: <tt>" + diff_html(before, after) + "</tt><br>" +
                          "<br>".join(html.escape(c) for c in changes))

    def set_busy(self, busy: bool) -> None:
        """Disable Translate, Plan and Apply while mission work runs."""
        for w in (self.translate_button, self.plan_button):
            w.setEnabled(not busy)
        if busy:
            self.apply_button.setEnabled(False)


def diff_html(before: str, after: str) -> str:
    """The repaired STL against the one it repaired, token by token: removed struck through in
    red, added in bold green."""
    a, b = re.findall(r"\w+|[^\w\s]", before), re.findall(r"\w+|[^\w\s]", after)
    out = []
    for op, i1, i2, j1, j2 in difflib.SequenceMatcher(a=a, b=b).get_opcodes():
        if op == "equal":
            out.append(html.escape("".join(a[i1:i2])))
            continue
        if i2 > i1:
            out.append(f"<span style='color:#c0392b;text-decoration:line-through'>{html.escape(''.join(a[i1:i2]))}</span>")
        if j2 > j1:
            out.append(f"<span style='color:#1e8449;font-weight:bold'>{html.escape(''.join(b[j1:j2]))}</span>")
    return "".join(out)
