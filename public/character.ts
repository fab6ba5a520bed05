import '../src/app/character-viewer.ts';
