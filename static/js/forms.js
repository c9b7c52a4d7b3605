// Forms marked data-drop-empty leave their empty fields out of the query string, so that a
// view's URL holds only what was chosen (the score table's state is its query string).
document.addEventListener("submit", (event) => {
  const form = event.target;
  if (!(form instanceof HTMLFormElement) || !form.hasAttribute("data-drop-empty")) return;
  for (const el of form.elements) {
    if (el.name && !el.value) el.disabled = true;
  }
});
