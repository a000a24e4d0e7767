// The js-aruco2 sources imported as text (Vite's ?raw).
declare module '*?raw' {
  const text: string;
  export default text;
}
